#!/usr/bin/env python3
"""The start-of-shearing transient of the shear_p50 preset against the specimen size (session 8).

    python3 docs/dem_studies/rve_s7/start_transient.py OUT.csv RUN_DIR [RUN_DIR ...]

For each RUN_DIR/shear_p50.timeseries.csv: the state at the end of the 50 kPa hold (stage 3) and, over
the rows of the shear stage (stage 4) with eps_1 <= 0.5 %, the lowest p (walls), p_contact (Love-Weber),
sigma_1 (axial wall stress) and coordination Z, each with the eps_1 of its row, and the eps_1 of the
first row from which p stays within 20 % of the hold's p (rows are time averages over 1000 steps)."""
import csv, os, sys

out, runs = sys.argv[1], sys.argv[2:]
cols = ['run', 'disks', 'seed', 'hold_p_kPa', 'hold_Z', 'min_p_kPa', 'eps1_min_p', 'min_p_contact_kPa',
        'min_sigma_1_kPa', 'eps1_min_sigma_1', 'min_Z', 'eps1_min_Z', 'eps1_p_within_20pct']
res = []
for d in runs:
    f = os.path.join(d, 'shear_p50.timeseries.csv')
    head = {l[2:].split(':', 1)[0]: l.split(':', 1)[1].strip() for l in open(f) if l.startswith('# ') and ':' in l}
    rows = [r for r in csv.DictReader(l for l in open(f) if not l.startswith('#'))]
    hold = [r for r in rows if r['stage'] == '3'][-1]
    sh = [r for r in rows if r['stage'] == '4' and float(r['eps_1']) <= 0.005]
    g = lambda r, k: float(r[k])
    lo = lambda k: min(sh, key=lambda r: g(r, k))
    p0 = g(hold, 'p')
    bad = [i for i, r in enumerate(sh) if abs(g(r, 'p') - p0) > 0.2 * p0]
    settle = g(sh[bad[-1] + 1], 'eps_1') if bad and bad[-1] + 1 < len(sh) else (g(sh[0], 'eps_1') if not bad else float('nan'))
    res.append(dict(run=os.path.basename(os.path.normpath(d)), disks=head['n_particles'], seed=head['seed'],
                    hold_p_kPa='%.1f' % (p0 / 1e3), hold_Z='%.3f' % g(hold, 'coordination'),
                    min_p_kPa='%.1f' % (g(lo('p'), 'p') / 1e3), eps1_min_p='%.4f' % g(lo('p'), 'eps_1'),
                    min_p_contact_kPa='%.1f' % (g(lo('p_contact'), 'p_contact') / 1e3),
                    min_sigma_1_kPa='%.1f' % (g(lo('sigma_1'), 'sigma_1') / 1e3), eps1_min_sigma_1='%.4f' % g(lo('sigma_1'), 'eps_1'),
                    min_Z='%.3f' % g(lo('coordination'), 'coordination'), eps1_min_Z='%.4f' % g(lo('coordination'), 'eps_1'),
                    eps1_p_within_20pct='%.4f' % settle))
with open(out + '.tmp', 'w') as o:
    o.write('# docs/dem_studies/rve_s7/start_transient.py %s\n' % ' '.join(sys.argv[1:]))
    w = csv.DictWriter(o, fieldnames=cols)
    w.writeheader()
    w.writerows(res)
os.replace(out + '.tmp', out)
for r in res:
    print(','.join(r[c] for c in cols))
