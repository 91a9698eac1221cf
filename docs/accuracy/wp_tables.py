#!/usr/bin/env python3
"""Markdown rows of the work-precision tables of docs/accuracy.md from the CSVs
(wp_<model>_<path>.csv written by `microplast-accuracy material-point --only wp`):

  python3 docs/accuracy/wp_tables.py microstructural    # or mcc; prints the table(s)
  python3 docs/accuracy/wp_tables.py mcc DIR            # the CSVs of another folder (a rerun into /tmp)

CSVs with the *_continuum columns (session 5 on): the first table is the
host asking for the consistent tangent (the UMAT contract); a second table
gives the explicit and forward-Euler runs with the continuum tangent
(implicit returns one matrix for both requests: its two timings agree to the
noise and are not repeated).
"""
import csv, math, os, sys

model = sys.argv[1]
here = sys.argv[2] if len(sys.argv) > 2 else os.path.dirname(os.path.abspath(__file__))
names = {0: "implicit", 1: "explicit", 2: "forward Euler", 3: "implicit + step error control"}
paths = ("constant_p", "constant_sigma3", "cyclic", "isotropic")


def rows_of(path):
    return list(csv.DictReader(l for l in open(os.path.join(here, f"wp_{model}_{path}.csv")) if not l.startswith("#")))


def groups(rows):
    for code in (0, 1, 2, 3):
        rs = [r for r in rows if int(float(r["integrator"])) == code
              # explicit: the even decades of STOL, 1e-2, 1e-4, 1e-6, 1e-8
              and (code != 1 or round(math.log10(float(r["stol"]))) % 2 == 0)]
        if not rs:
            continue
        if code == 1:
            setting = "STOL " + " / ".join("%.0e" % float(r["stol"]) for r in rs) + ", %d steps" % int(float(rs[0]["steps"]))
        elif code == 3:
            setting = "tol " + " / ".join("%.0e" % float(r["stol"]) for r in rs) + ", %d steps" % int(float(rs[0]["steps"]))
        else:
            setting = " / ".join("%d" % int(float(r["steps"])) for r in rs) + " steps"
        yield code, setting, rs


def table(suffix, codes):
    print(f"| path | integrator | setting | error | error_stress | error_integrator | CPU per path | host iterations | cuts |"
          if not suffix else "| path | integrator | setting | error | error_stress | CPU per path | host iterations | cuts |")
    print("|---|---|---|---|---|---|---|---|---|" if not suffix else "|---|---|---|---|---|---|---|---|")
    done_key = "completed" + suffix
    for path in paths:
        for code, setting, rs in groups(rows_of(path)):
            if code not in codes:
                continue
            done = lambda r, text: text if float(r[done_key]) == 1 else "n.c."
            col = lambda fmt, key, scale=1.0, unit="": " / ".join(done(r, fmt % (float(r[key]) * scale) + unit) for r in rs)
            ints = lambda key: " / ".join("%d" % int(float(r[key])) for r in rs)
            cells = [path, names[code], setting, col('%.3g', 'error' + suffix, 100, ' %'),
                     col('%.3g', 'error_stress' + suffix, 100, ' %')]
            if not suffix:
                cells.append(col('%.2g', 'error_integrator'))
            cells += [col('%.2g', 'cpu_s' + suffix, 1e3, ' ms'), ints('host_iterations' + suffix), ints('step_cuts' + suffix)]
            print("| " + " | ".join(cells) + " |")


table("", (0, 1, 2, 3))
if "cpu_s_continuum" in rows_of("constant_p")[0]:
    print()
    print("With the continuum tangent (TangentRequest::continuum), explicit and forward Euler:")
    print()
    table("_continuum", (1, 2))
