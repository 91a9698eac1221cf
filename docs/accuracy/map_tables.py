#!/usr/bin/env python3
"""Markdown rows of the map tables of docs/accuracy.md from the map summaries
(map_summary_<model>[tag].csv written by `microplast-accuracy material-point --only maps`):

  python3 docs/accuracy/map_tables.py microstructural            # map_summary_microstructural.csv
  python3 docs/accuracy/map_tables.py microstructural _eta_fade1e-6
  python3 docs/accuracy/map_tables.py mcc
  python3 docs/accuracy/map_tables.py mcc "" DIR                  # the CSVs of another folder
"""
import csv, os, sys

model = sys.argv[1]
tag = sys.argv[2] if len(sys.argv) > 2 else ""
here = sys.argv[3] if len(sys.argv) > 3 else os.path.dirname(os.path.abspath(__file__))
label = {"microstructural": "microstructural", "mcc": "MCC"}[model] + (", η_fade 1e-6" if "1e-6" in tag else "")
starts = ["tip", "critical_state", "dry_side", "low_p"]
names = {0: "implicit", 2: "forward Euler"}
rows = list(csv.DictReader(l for l in open(os.path.join(here, f"map_summary_{model}{tag}.csv")) if not l.startswith("#")))
print("| model | start (p, q kPa) | integrator | max / median error (points with reference) | ok | failed safely | flagged | unsafe or silent (2–5) | max iterations |")
print("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    code = int(float(r["integrator"]))
    name = names.get(code) or "explicit STOL %.0e" % float(r["stol"])
    f = lambda k: int(float(r[k]))
    unsafe = sum(f(k) for k in ("unsafe_failure", "silent_nan", "silent_negative_p", "silent_drift"))
    print(f"| {label} | {starts[f('start')]} ({float(r['p']) / 1e3:.0f}, {float(r['q']) / 1e3:.0f}) | {name} | "
          f"{float(r['max_error_pct']):.3g} % / {float(r['median_error_pct']):.3g} % ({f('reference_points')}) | "
          f"{f('ok')} | {f('failed_safely')} | {f('flagged_unreliable')} | {unsafe} | {f('max_iterations')} |")
