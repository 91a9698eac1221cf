#!/usr/bin/env python3
"""Summary of a trace written by trace.sh: calls, calls with >= 5000 substeps, calls stopped at max_substeps
(1e5), and where the sampled substeps (every 5000th) lie: inside the tip fade, q/p < eta_fade = 1e-3, and in
calls that start at q = 0 (the isotropic start of the shearing)."""
import re
import sys

calls, cur = [], None
for line in open(sys.argv[1]):
    if line.startswith("TRACE dstrain"):
        cur = {"d": [float(x) for x in line.split("=")[1].split()], "rows": []}
        calls.append(cur)
    elif line.startswith("TRACE nsub=") and cur is not None:
        cur["rows"].append(dict(re.findall(r"(\w+)=([^\s]+)", line)))
nsub = lambda r: int(r["nsub"])
big = [c for c in calls if max(nsub(r) for r in c["rows"]) >= 5000]
stopped = [c for c in calls if max(nsub(r) for r in c["rows"]) >= 100000]
rows = [r for c in calls for r in c["rows"] if nsub(r) >= 5000]
inside = sum(1 for r in rows if float(r["q"]) / float(r["p"]) < 1e-3)
from_isotropic = sum(1 for c in calls if float(c["rows"][0]["q"]) == 0 for r in c["rows"] if nsub(r) >= 5000)
print(f"calls {len(calls)}, with >= 5000 substeps {len(big)}, stopped at 1e5 substeps {len(stopped)}")
print(f"sampled substeps (every 5000th) {len(rows)}, of them inside the tip fade (q/p < 1e-3) {inside}, "
      f"in calls that start at q = 0 {from_isotropic}")
for c in stopped:
    a, b = c["rows"][0], c["rows"][-1]
    qp = [float(r["q"]) / float(r["p"]) for r in c["rows"] if nsub(r) >= 5000]
    print(f"  stopped: d_eps_1 {c['d'][0]:.3e} d_eps_3 {c['d'][1]:.3e} (tension +) from p {a['p']} q {a['q']}; "
          f"at 1e5 substeps T {b['T']} dT {b['dT']} p {b['p']} q {b['q']}, q/p {min(qp):.2e}..{max(qp):.2e}")
