#!/usr/bin/env python3
"""Markdown rows of the work-precision tables of docs/accuracy.md from the CSVs
(wp_<model>_<path>.csv written by `microplast-accuracy material-point --only wp`):

  python3 docs/accuracy/wp_tables.py microstructural    # or mcc; prints the table
"""
import csv, math, os, sys

here = os.path.dirname(os.path.abspath(__file__))
model = sys.argv[1]
names = {0: "implicit", 1: "explicit", 2: "forward Euler"}
print("| path | integrator | setting | error | error_stress | error_integrator | CPU per path | host iterations | cuts |")
print("|---|---|---|---|---|---|---|---|---|")
for path in ("constant_p", "constant_sigma3", "cyclic", "isotropic"):
    rows = list(csv.DictReader(l for l in open(os.path.join(here, f"wp_{model}_{path}.csv")) if not l.startswith("#")))
    for code in (0, 1, 2):
        rs = [r for r in rows if int(float(r["integrator"])) == code
              # explicit: the even decades of STOL, 1e-2, 1e-4, 1e-6, 1e-8
              and (code != 1 or round(math.log10(float(r["stol"]))) % 2 == 0)]
        if not rs:
            continue
        done = lambda r, text: text if float(r["completed"]) == 1 else "n.c."
        if code == 1:
            setting = "STOL " + " / ".join("%.0e" % float(r["stol"]) for r in rs) + ", %d steps" % int(float(rs[0]["steps"]))
        else:
            setting = " / ".join("%d" % int(float(r["steps"])) for r in rs) + " steps"
        col = lambda fmt, key, scale=1.0, unit="": " / ".join(done(r, fmt % (float(r[key]) * scale) + unit) for r in rs)
        print(f"| {path} | {names[code]} | {setting} | {col('%.3g', 'error', 100, ' %')} | "
              f"{col('%.3g', 'error_stress', 100, ' %')} | {col('%.2g', 'error_integrator')} | "
              f"{col('%.2g', 'cpu_s', 1e3, ' ms')} | {' / '.join('%d' % int(float(r['host_iterations'])) for r in rs)} | "
              f"{' / '.join('%d' % int(float(r['step_cuts'])) for r in rs)} |")
