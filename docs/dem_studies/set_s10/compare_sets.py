#!/usr/bin/env python3
"""Compares a DEM data folder with another one file by file (the s10 set against s6):
    python3 docs/dem_studies/set_s10/compare_sets.py REF_DIR NEW_DIR NAME [N_STAGES]
NAME is the scenario name (isotropic, shear_p50, ...): REF_DIR/NAME.timeseries.csv etc.
Header lines that name the binary or the scenario source ('# program:', '# version:', '# scenario:', the packing's
'# microplast-dem packing, ... <version>' line) and '# force_shares:' (written since session 11: the force
shares of the run, which change no number on one thread) are left out; everything else is compared as text.
Without N_STAGES every file must be equal. With N_STAGES (the index of the first stage allowed to
differ, e.g. 4 = the shear stage of shear_p50) only the data rows of the time series and of the e-lg p
file with stage < N_STAGES must be equal, and the contact snapshots of those stages (every snapshot
whose name has no '_shear_'); the others are listed as 'differs (allowed)'.
Prints one line per file; exit 1 if a file that must be equal differs or is missing."""
import glob, os, sys

ref, new, name = sys.argv[1], sys.argv[2], sys.argv[3]
n_stages = int(sys.argv[4]) if len(sys.argv) > 4 else None
SKIP = ("# program:", "# version:", "# scenario:", "# microplast-dem packing,", "# force_shares:")


def lines(path):
    return [l for l in open(path) if not l.startswith(SKIP)]


def staged_rows(path, n):
    """comment lines + column names + data rows of stages < n"""
    out, k = [], None
    for l in lines(path):
        if l.startswith("#"):
            out.append(l)
        elif k is None:
            k = l.rstrip("\n").split(",").index("stage")
            out.append(l)
        elif int(float(l.split(",")[k])) < n:
            out.append(l)
    return out


def short(f):
    return f.replace(name + "_", "", 1) if f.startswith(name + "_") else f.replace(name, "", 1)


bad = 0
summary = {"equal": [], "differs (allowed)": [], "DIFFERS": [], "missing": []}
files = sorted({os.path.basename(f) for d in (ref, new) for f in glob.glob(f"{d}/{name}*")
                if f.endswith((".timeseries.csv", ".elgp.csv", ".final_packing.txt", ".contacts.csv"))})
for f in files:
    a, b = os.path.join(ref, f), os.path.join(new, f)
    if not (os.path.exists(a) and os.path.exists(b)):
        must = n_stages is None or "_shear_" not in f
        print(f"{f}: only in {'REF' if os.path.exists(a) else 'NEW'}" + ("" if not must else "  <-- MISSING"))
        bad += must
        summary["missing" if must else "differs (allowed)"].append(short(f))
        continue
    if n_stages is None:
        eq, must = lines(a) == lines(b), True
        what = f"{len(lines(b))} lines"
    elif f.endswith((".timeseries.csv", ".elgp.csv")):
        ra, rb = staged_rows(a, n_stages), staged_rows(b, n_stages)
        eq, must = ra == rb, True
        what = f"{sum(not l.startswith('#') for l in rb) - 1} rows of stages < {n_stages}"
        if not eq:
            d = next((i for i, (x, y) in enumerate(zip(ra, rb)) if x != y), min(len(ra), len(rb)))
            what += f", first difference at line {d} of the compared lines ({len(ra)} / {len(rb)})"
        full = lines(a) == lines(b)
        what += "; whole file " + ("equal" if full else "differs (later stages)")
    else:
        must = "_shear_" not in f and not f.endswith(".final_packing.txt")
        eq = lines(a) == lines(b)
        what = f"{len(lines(b))} lines"
    status = "equal" if eq else ("DIFFERS" if must else "differs (allowed)")
    print(f"{f}: {status} ({what})")
    bad += must and not eq
    summary[status].append(short(f))
print(f"{len(files)} files: {len(summary['equal'])} equal ({' '.join(summary['equal'])})"
      + (f"; {len(summary['differs (allowed)'])} differ from the stage {n_stages} on (the final packing and the snapshots"
         " of that stage, some of them at other eps_1 and so with other names)" if summary["differs (allowed)"] else "")
      + "".join(f"; {k} {len(v)}: {' '.join(v)}" for k, v in summary.items() if k in ("DIFFERS", "missing") and v))
sys.exit(1 if bad else 0)
