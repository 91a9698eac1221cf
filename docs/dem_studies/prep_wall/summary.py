#!/usr/bin/env python3
"""Overshoot of the preparation (max row p of stage 0 'prep' after the network formed), e and Z at the
end of the 5 kPa hold, steps and CPU, for every RUN_ROOT/<tag>/ of run_prep.sh.
    python3 docs/dem_studies/prep_wall/summary.py RUN_ROOT [OUT.csv]"""
import csv, glob, os, sys
rows = []
for d in sorted(glob.glob(os.path.join(sys.argv[1], "*"))):
    f = os.path.join(d, "prep.timeseries.csv")
    if not os.path.exists(f):
        continue
    r = list(csv.DictReader(l for l in open(f) if not l.startswith("#")))
    s0 = [x for x in r if float(x["stage"]) == 0]
    s1 = [x for x in r if float(x["stage"]) == 1]
    jam = [x for x in s0 if float(x["coordination"]) >= 1.0]
    peak = max((float(x["p"]) for x in jam), default=float("nan"))
    t = open(os.path.join(d, "time.txt")).read().split() if os.path.exists(os.path.join(d, "time.txt")) else ["nan"] * 3
    end = s1[-1] if s1 else (s0[-1] if s0 else None)
    n = int(open(f).read().split("# n_particles:")[1].split()[0]) if "# n_particles:" in open(f).read() else 0
    rows.append(dict(tag=os.path.basename(d), prep_steps=int(float(s0[-1]["step"])) if s0 else 0,
                     overshoot_kPa=round(peak / 1e3, 2), e0=round(float(end["e"]), 4) if end else "",
                     Z=round(float(end["coordination"]), 3) if end else "", p_end_kPa=round(float(end["p"]) / 1e3, 3) if end else "",
                     done=bool(s1), cpu_s=round(float(t[0]) + float(t[1]), 1) if t[0] != "nan" else "", wall_s=t[2]))
w = csv.DictWriter(open(sys.argv[2], "w") if len(sys.argv) > 2 else sys.stdout, fieldnames=list(rows[0].keys()) if rows else ["tag"])
w.writeheader(); w.writerows(rows)
