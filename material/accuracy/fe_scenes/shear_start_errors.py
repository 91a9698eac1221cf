#!/usr/bin/env python3
"""Errors of the meshed-scene runs of run_meshed.sh with the axial strain
counted from the start of shearing (docs/accuracy/fe_meshed.md, session 5).

microplast-accuracy fe compares sigma_1/sigma_3 along the total eps_1, which
includes the isotropic stage. Explicit substepping ends the isotropic stage at
a slightly different eps_1 than the implicit 10-step reference (STOL 1e-4:
8.1258e-3 against 8.1933e-3), and where the ratio rises steeply at the start
of shearing (d ratio/d eps_1 ~ 130) that offset alone reads as ~1 %. This
script gives both: the error along eps_1 - eps_1(start of shearing) and the
isotropic offset.

  material/accuracy/fe_scenes/shear_start_errors.py RUNS_DIR OUT.csv

RUNS_DIR: the fe_runs/ folder of run_meshed.sh (specimen_reference_implicit_200
and specimen_int*_stol*_steps*). Runs without curve.csv, or whose log says
they stopped ("giving up", "stopped before the end"), are listed as not
completed (a stopped run keeps its isotropic offset).
"""
import bisect
import csv
import glob
import os
import re
import sys


def load(d):
    with open(os.path.join(d, "curve.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    iso = [r for r in rows if float(r["stage"]) != 2]
    shear = [r for r in rows if float(r["stage"]) == 2]
    e0 = float(iso[-1]["eps_1"])
    return e0, [(0.0, float(iso[-1]["stress_ratio"]))] + [(float(r["eps_1"]) - e0, float(r["stress_ratio"])) for r in shear]


def interp(c, x):
    xs = [a for a, _ in c]
    i = bisect.bisect_left(xs, x)
    if i == 0:
        return c[0][1] if abs(x - xs[0]) < 1e-15 else None
    if i >= len(xs):
        return c[-1][1] if x <= xs[-1] + 1e-12 else None
    (x0, y0), (x1, y1) = c[i - 1], c[i]
    return y0 + (y1 - y0) * (x - x0) / (x1 - x0)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    runs, out = sys.argv[1], sys.argv[2]
    e0_ref, ref = load(os.path.join(runs, "specimen_reference_implicit_200"))
    lines = []
    for d in sorted(glob.glob(os.path.join(runs, "specimen_int*_stol*_steps*"))):
        if d.endswith(".log"):
            continue
        m = re.search(r"int(\d)_stol([0-9.e+-]+)_steps(\d+)$", d)
        integrator, stol, steps = int(m.group(1)), float(m.group(2)), int(m.group(3))
        if not os.path.exists(os.path.join(d, "curve.csv")):
            lines.append([integrator, stol, steps, 0, "", "", "", ""])
            continue
        e0, c = load(d)
        log = d + ".log"
        stopped = os.path.exists(log) and any(
            s in open(log, errors="replace").read() for s in ("giving up", "stopped before the end"))
        if stopped:  # a partial curve (session 7: forward Euler ends after the isotropic stage)
            lines.append([integrator, stol, steps, 0, "%.7g" % (e0 - e0_ref), "", "", ""])
            continue
        worst, where = 0.0, 0.0
        for x, y in c[1:]:
            yr = interp(ref, x)
            if yr is not None and abs(y - yr) / yr > worst:
                worst, where = abs(y - yr) / yr, x
        final = abs(c[-1][1] - ref[-1][1]) / ref[-1][1]
        lines.append([integrator, stol, steps, 1, "%.7g" % (e0 - e0_ref), "%.4g" % worst, "%.4g" % where, "%.4g" % final])
    lines.sort(key=lambda r: (r[0], -r[1], r[2]))
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write("# made_with: material/accuracy/fe_scenes/shear_start_errors.py %s\n" % runs)
        f.write("# error: |ratio - ratio_ref| / ratio_ref of sigma_1/sigma_3 against the implicit 200-step reference, "
                "along eps_1 - eps_1(start of shearing); eps1_offset: eps_1 at the start of shearing minus the reference's\n")
        f.write("integrator,stol,steps,completed,eps1_offset_at_shear_start,error_max_from_shear_start,"
                "eps1_from_shear_start_at_max,error_final\n")
        for r in lines:
            f.write(",".join(str(v) for v in r) + "\n")
    os.replace(tmp, out)
    print(open(out).read())


if __name__ == "__main__":
    main()
