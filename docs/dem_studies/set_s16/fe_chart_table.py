#!/usr/bin/env python3
"""The table of docs/fe_demo.md ("The chart"): per chart CSV (microplast-fe-biaxial chart) the largest sigma_1/sigma_3
and its eps_1, the ratio and eps_v at the row nearest eps_1 = 10 %, the largest eps_v (contraction) and its eps_1,
and for the model curves the eps_1 where sigma_1/sigma_3 - 1 first reaches 99 % of its final rise.
    python3 docs/dem_studies/set_s16/fe_chart_table.py OUT.csv CHART_CSV..."""
import os, sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from study_csv import rows_of, write_table  # noqa: E402

out, files = sys.argv[1], sys.argv[2:]
rows = []
for f in files:
    r = rows_of(f)
    e1 = [float(x['eps_1']) for x in r]
    R = [float(x['stress_ratio']) for x in r]
    ev = [float(x['eps_v']) for x in r]
    i_max = max(range(len(R)), key=R.__getitem__)
    i10 = min(range(len(e1)), key=lambda i: abs(e1[i] - 0.10))
    i_ev = max(range(len(ev)), key=ev.__getitem__)
    rise = R[-1] - 1
    i99 = next(i for i in range(len(R)) if R[i] - 1 >= 0.99 * rise)
    rows.append({'curve': os.path.basename(f), 'R_max': '%.3f' % R[i_max], 'eps_1_at_R_max_pct': '%.1f' % (100 * e1[i_max]),
                 'eps_1_nearest_10pct': '%.2f' % (100 * e1[i10]), 'R_at_10pct': '%.3f' % R[i10],
                 'eps_v_at_10pct_pct': '%.2f' % (100 * ev[i10]), 'eps_v_max_pct': '%.2f' % (100 * ev[i_ev]),
                 'eps_1_at_eps_v_max_pct': '%.1f' % (100 * e1[i_ev]), 'eps_1_99pct_of_rise_pct': '%.1f' % (100 * e1[i99])})
write_table(out, 'python3 docs/dem_studies/set_s16/fe_chart_table.py %s %s' % (out, ' '.join(files)), rows)
for x in rows:
    print(' | '.join(x.values()))
