#!/usr/bin/env python3
"""The models against the DEM per pressure (session 16): the RMS errors of compare_rms_all.csv
(calibration/analysis/compare_models.sh, written by regenerate_default.sh) grouped by the runs' pressure
(nearest 50 kPa): the seed-1 run (the set's own, runs 0-2 of the manifest), and the mean and sample sd over
every run at that pressure (5 seeds since session 16).
    python3 docs/dem_studies/set_s16/rms_by_pressure.py OUT.csv LABEL=compare_rms_all.csv ..."""
import os, statistics as st, sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from study_csv import rows_of, write_table  # noqa: E402

out, args = sys.argv[1], sys.argv[2:]
rows = []
for a in args:
    lab, path = a.split('=', 1)
    g = {}
    for r in rows_of(path):
        key = (r['variant'], r['model'], round(float(r['p']) / 5e4) * 50)
        g.setdefault(key, []).append((int(r['run']), float(r['rms_stress_ratio']), float(r['rms_eps_v'])))
    for (var, model, p), v in sorted(g.items()):
        own = min(v)  # the lowest run index at that pressure: the set's own (seed-1) run
        rs, re = [x[1] for x in v], [x[2] for x in v]
        rows.append({'set': lab, 'variant': var, 'model': model, 'p_kPa': p, 'runs': len(v),
                     'rms_ratio_seed1': '%.4f' % own[1], 'rms_ratio_mean': '%.4f' % st.mean(rs),
                     'rms_ratio_sd': '%.4f' % (st.stdev(rs) if len(rs) > 1 else 0.0),
                     'rms_eps_v_seed1': '%.5f' % own[2], 'rms_eps_v_mean': '%.5f' % st.mean(re)})
write_table(out, 'python3 docs/dem_studies/set_s16/rms_by_pressure.py %s %s' % (out, ' '.join(args)), rows)
for r in rows:
    print(' | '.join(str(x) for x in r.values()))
