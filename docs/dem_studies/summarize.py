#!/usr/bin/env python3
"""Summary numbers of microplast-dem shear runs (time series CSV): mean p and its scatter,
peak of sigma1/sigma3 from the wall stresses and from Love-Weber, both smoothed over a window
of axial strain (default 0.5 %: the 1000-step rows still scatter by +-20 % because of the
stick-slip of the stiff contacts), residual ratio (mean over the last 2 %), eps_v maximum
(contraction) and end (dilation), coordination at start/end, mean inertial number.
    python3 docs/dem_studies/summarize.py [--window 0.005] run.timeseries.csv ...  > table.csv"""
import csv, statistics as st, sys
args = sys.argv[1:]
win = 0.005
if args and args[0] == '--window':
    win = float(args[1]); args = args[2:]
cols = ['run', 'n_particles', 'e_start', 'p_mean_kPa', 'p_sd_kPa', 'peak_ratio_wall', 'eps1_peak_wall', 'peak_ratio_lw',
        'eps1_peak_lw', 'residual_ratio_wall', 'residual_ratio_lw', 'eps_v_max_pct', 'eps1_at_eps_v_max', 'eps_v_end_pct',
        'Z_start', 'Z_end', 'inertial_number_mean', 'window_eps1', 'eps1_end']
w = csv.writer(sys.stdout)
w.writerow(cols)
def smooth(x, y, h):
    out = []
    lo = 0
    for i in range(len(x)):
        a = [y[k] for k in range(len(x)) if abs(x[k] - x[i]) <= h / 2]
        out.append(sum(a) / len(a))
    return out
for path in args:
    lines = open(path).read().splitlines()
    n = next((l.split(':', 1)[1].strip() for l in lines if l.startswith('# n_particles:')), '')
    rows = list(csv.DictReader(l for l in lines if not l.startswith('#')))
    last = max(int(float(r['stage'])) for r in rows)
    sh = [r for r in rows if int(float(r['stage'])) == last]
    f = lambda r, k: float(r[k])
    e1 = [f(r, 'eps_1') for r in sh]
    s1 = smooth(e1, [f(r, 'sigma_1') for r in sh], win)
    s3 = smooth(e1, [f(r, 'sigma_3') for r in sh], win)
    l1 = smooth(e1, [f(r, 'sigma_1_contact') for r in sh], win)
    l3 = smooth(e1, [f(r, 'sigma_3_contact') for r in sh], win)
    Rw = [a / b for a, b in zip(s1, s3)]
    Rl = [a / b for a, b in zip(l1, l3)]
    iw = max(range(len(Rw)), key=lambda i: Rw[i])
    il = max(range(len(Rl)), key=lambda i: Rl[i])
    end = [i for i in range(len(e1)) if e1[i] >= e1[-1] - 0.02]
    ev = [f(r, 'eps_v') for r in sh]
    jv = max(range(len(ev)), key=lambda j: ev[j])
    ps = [f(r, 'p') for r in sh]
    w.writerow([path.split('/')[-1].replace('.timeseries.csv', ''), n, '%.5f' % f(sh[0], 'e'), '%.2f' % (st.mean(ps) / 1e3),
                '%.2f' % (st.pstdev(ps) / 1e3), '%.3f' % Rw[iw], '%.4f' % e1[iw], '%.3f' % Rl[il], '%.4f' % e1[il],
                '%.3f' % st.mean(Rw[i] for i in end), '%.3f' % st.mean(Rl[i] for i in end), '%.3f' % (100 * ev[jv]),
                '%.4f' % e1[jv], '%.3f' % (100 * ev[-1]), sh[0]['coordination'][:6], sh[-1]['coordination'][:6],
                '%.2e' % st.mean(f(r, 'inertial_number') for r in sh[1:]), win, '%.4f' % e1[-1]])
