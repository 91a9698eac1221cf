#!/usr/bin/env python3
"""Compare the work-precision CSVs of two folders, every column but the CPU times:

  python3 docs/accuracy/wp_diff.py OLD_DIR NEW_DIR   # lists every value whose relative change exceeds 1e-9
"""
import csv, sys, os, glob, math
old, new = sys.argv[1], sys.argv[2]
skip = {"cpu_s", "cpu_s_continuum"}
names = {0: "implicit", 1: "explicit", 2: "forward_euler", 3: "implicit_step_error_control"}
def rows(p):
    return list(csv.DictReader(l for l in open(p) if not l.startswith("#")))
for f in sorted(glob.glob(os.path.join(new, "wp_*.csv"))):
    b = os.path.basename(f); o = os.path.join(old, b)
    if not os.path.exists(o): print(b, "no old"); continue
    ro, rn = rows(o), rows(f)
    if len(ro) != len(rn): print(b, "row count", len(ro), len(rn))
    nd = 0
    for a, c in zip(ro, rn):
        diffs = []
        for k in c:
            if k in skip: continue
            x, y = float(a[k]), float(c[k])
            if x == y: continue
            rel = abs(x - y) / max(abs(x), abs(y), 1e-300)
            if rel > 1e-9: diffs.append(f"{k} {x:.4g}->{y:.4g}")
        if diffs:
            nd += 1
            print(f"{b}: {names.get(int(float(c['integrator'])), c['integrator'])} stol={c['stol']} steps={c['steps']}: " + "; ".join(diffs))
    if nd == 0: print(b, "identical but CPU")
