#!/usr/bin/env python3
"""Regenerates the DEM study tables and figures of docs/dem_studies/ from the committed time
series (runs/ and calibration/data/dem/), with summarize.py (0.5 % eps1 smoothing window):
  rve.csv/.png   RVE size (500 x3 seeds, 1500, 5651, 20000): e0 at 5 kPa, peak/residual sigma1/sigma3, Z, cost
  rate.csv/.png  inertial number 3e-4 .. 1e-2 against the peak (500 disks, same packing)
  dt.csv/.png    time step fraction of dt_c (implicit dashpot) and the explicit dashpot
  fig3_5651_smoothed.csv/.png  the 5651-disk p = 50 kPa curve, raw rows and 0.5 % window
    python3 docs/dem_studies/make_figures.py
    python3 docs/dem_studies/make_figures.py --fig3 SRC NAME [TITLE]   only the Fig. 3 figure of the time
        series SRC into NAME.csv/.png/.gp (session 7: fig3_5651_s6_smoothed from calibration/data/dem/shear_p50_5651_s6)"""
import csv, io, os, subprocess, sys
here = os.path.dirname(os.path.abspath(__file__))
root = os.path.abspath(os.path.join(here, '..', '..'))
runs = os.path.join(here, 'runs')
def summary(files):
    out = subprocess.run([sys.executable, os.path.join(here, 'summarize.py')] + files, check=True, capture_output=True,
                         text=True).stdout
    return list(csv.DictReader(io.StringIO(out)))
times = {r['case']: r for r in csv.DictReader(open(os.path.join(runs, 'times.csv')))}
def e0_of(elgp):
    rows = [r for r in csv.DictReader(l for l in open(elgp) if not l.startswith('#'))]
    r = rows[1]  # the 5 kPa hold after the preparation
    return float(r['p']), float(r['e']), float(r['coordination'])
def gp(name, body):
    path = os.path.join(here, name + '.gp')
    open(path, 'w').write("set terminal pngcairo size 1000,650 font ',12'\nset output '%s/%s.png'\nset datafile separator ','\n"
                          % (here, name) + body)
    subprocess.run(['gnuplot', path], check=True)
# ---- smoothed Fig. 3 of a 5651-disk p = 50 kPa run
def fig3(src, name, title):
    rows = [r for r in csv.DictReader(l for l in open(src) if not l.startswith('#'))]
    last = max(int(float(r['stage'])) for r in rows)
    sh = [r for r in rows if int(float(r['stage'])) == last]
    e1 = [float(r['eps_1']) for r in sh]
    def sm(k):
        v = [float(r[k]) for r in sh]
        return [sum(v[j] for j in range(len(v)) if abs(e1[j] - e1[i]) <= 0.0025) /
                sum(1 for j in range(len(v)) if abs(e1[j] - e1[i]) <= 0.0025) for i in range(len(v))]
    s1, s3, l1, l3 = sm('sigma_1'), sm('sigma_3'), sm('sigma_1_contact'), sm('sigma_3_contact')
    with open(os.path.join(here, name + '.csv'), 'w') as f:
        w = csv.writer(f)
        w.writerow(['eps_1_pct', 'stress_ratio_row', 'stress_ratio_wall_window', 'stress_ratio_lw_window', 'eps_v_pct', 'eps_3_pct', 'p_kPa'])
        for i, r in enumerate(sh):
            w.writerow(['%.4f' % (100 * e1[i]), r['stress_ratio'], '%.4f' % (s1[i] / s3[i]), '%.4f' % (l1[i] / l3[i]),
                        '%.4f' % (100 * float(r['eps_v'])), '%.4f' % (100 * float(r['eps_3'])), '%.3f' % (float(r['p']) / 1e3)])
    # (session 32: the ratio axis cut at 0.5 and 4.5, so that the window means and the paper's 2.2 are not
    # squeezed under the rows' spikes (up to 6.4 in the seed-1 run), and the legends boxed)
    gp(name, """set multiplot layout 2,1
set key top left box opaque
set xlabel 'eps_1 [%%]'
set ylabel 'sigma_1/sigma_3'
set yrange [0.5:4.5]
set title '%s'
plot '%s/%s.csv' every ::1 using 1:2 with lines lc rgb '#bbbbbb' title 'rows (walls; axis cut at 0.5 and 4.5)', \\
     '' every ::1 using 1:3 with lines lw 2 title 'walls, 0.5 %% window', '' every ::1 using 1:4 with lines lw 2 title 'Love-Weber, 0.5 %% window', \\
     2.2 with lines dt 2 lc rgb '#888888' title 'paper peak 2.2'
set ylabel 'strain [%%] (compression positive)'
set yrange [*:*]
set key bottom left box opaque
set title 'volumetric strain'
plot '' every ::1 using 1:5 with lines lw 2 title 'eps_v'
unset multiplot
""" % (title, here, name))


FIG3_TITLE = '5651 disks, p = 50 kPa: rows (1000-step means) and 0.5 % eps_1 window'
if len(sys.argv) > 1 and sys.argv[1] == '--fig3':  # only this figure, from another run: --fig3 SRC NAME [TITLE]
    fig3(sys.argv[2], sys.argv[3], sys.argv[4] if len(sys.argv) > 4 else FIG3_TITLE)
    sys.exit(0)
# ---- RVE size
rve = [('rve_shear_p50_500', 'runs/rve_shear_p50_500', 500, 1), ('rve_shear_p50_500_s2', 'runs/rve_shear_p50_500_s2', 500, 2),
       ('rve_shear_p50_500_s3', 'runs/rve_shear_p50_500_s3', 500, 3), ('rve_shear_p50_1500', 'runs/rve_shear_p50_1500', 1500, 1),
       # session 3 (binary of a4cafeb): seeds 2, 3 at 1500 disks, 3000 disks
       ('rve_shear_p50_1500_s2', 'runs/rve_shear_p50_1500_s2', 1500, 2), ('rve_shear_p50_1500_s3', 'runs/rve_shear_p50_1500_s3', 1500, 3),
       ('rve_shear_p50_3000', 'runs/rve_shear_p50_3000', 3000, 1)]
files = [os.path.join(here, b + '.timeseries.csv') for _, b, _, _ in rve] + \
        [os.path.join(root, 'calibration/data/dem/shear_p50_5651/shear_p50.timeseries.csv')]
S = summary(files)
with open(os.path.join(here, 'rve.csv'), 'w') as f:
    w = csv.writer(f)
    w.writerow(['n_particles', 'seed', 'e0_5kPa', 'Z_5kPa', 'peak_ratio_wall', 'peak_ratio_lw', 'eps1_peak_wall',
                'residual_ratio_wall', 'eps_v_max_pct', 'eps_v_end_pct', 'p_sd_kPa', 'cpu_s', 'wall_s', 'run'])
    for (case, b, n, seed), s in zip(rve, S):
        _, e0, z = e0_of(os.path.join(here, b + '.elgp.csv'))
        t = times[case]
        w.writerow([n, seed, '%.5f' % e0, '%.3f' % z, s['peak_ratio_wall'], s['peak_ratio_lw'], s['eps1_peak_wall'],
                    s['residual_ratio_wall'], s['eps_v_max_pct'], s['eps_v_end_pct'], s['p_sd_kPa'], t['cpu_s'], t['wall_s'], case])
    s = S[-1]
    _, e0, z = e0_of(os.path.join(root, 'calibration/data/dem/isotropic_5651/isotropic.elgp.csv'))
    cpu = float(times['paper_isotropic_5651']['cpu_s']) + float(times['shear_p50_5651_from_iso']['cpu_s'])
    wall = float(times['paper_isotropic_5651']['wall_s']) + float(times['shear_p50_5651_from_iso']['wall_s'])
    w.writerow([5651, 1, '%.5f' % e0, '%.3f' % z, s['peak_ratio_wall'], s['peak_ratio_lw'], s['eps1_peak_wall'],
                s['residual_ratio_wall'], s['eps_v_max_pct'], s['eps_v_end_pct'], s['p_sd_kPa'], '%.1f' % cpu, '%.1f' % wall,
                'isotropic_5651 + shear_p50_5651 (from the 50 kPa hold)'])
    # session 3: 20000 disks, preset shear_p50 with its own preparation (session 3; may end before eps1 = 10 %)
    big = 'rve_shear_p50_20000'
    if os.path.exists(os.path.join(runs, big + '.timeseries.csv')):
        s = summary([os.path.join(runs, big + '.timeseries.csv')])[0]
        _, e0, z = e0_of(os.path.join(runs, big + '.elgp.csv'))
        t = times[big]
        w.writerow([20000, 1, '%.5f' % e0, '%.3f' % z, s['peak_ratio_wall'], s['peak_ratio_lw'], s['eps1_peak_wall'],
                    s['residual_ratio_wall'], s['eps_v_max_pct'], s['eps_v_end_pct'], s['p_sd_kPa'], t['cpu_s'], t['wall_s'],
                    big + ' (preset shear_p50, own preparation; sheared to eps1 = %s)' % s.get('eps1_end', '?')])
gp('rve', """set logscale x
set xrange [300:10000]
set key top right
set xlabel 'disks'
set ylabel 'sigma_1/sigma_3 (0.5 %% window)'
set y2label 'void ratio e0 at 5 kPa'
set y2tics
set ytics nomirror
set title 'RVE size at p = 50 kPa (walls, seeds 1-3 at 500 and 1500 disks; 20000: preparation failed): peak and residual stress ratio, e0'
plot '%s/rve.csv' every ::1 using 1:5 with points pt 7 ps 1.5 title 'peak (walls)', \\
     '' every ::1 using 1:6 with points pt 5 ps 1.3 title 'peak (Love-Weber)', \\
     '' every ::1 using 1:8 with points pt 9 ps 1.3 title 'residual, last 2 %% (walls)', \\
     '' every ::1 using 1:3 axes x1y2 with linespoints pt 13 ps 1.3 title 'e0 (right axis)', \\
     2.2 with lines dt 2 lc rgb '#888888' title 'paper peak 2.2'
""" % here)
# ---- rate
rate = [('study500_rate_I3e-04', 3e-4), ('study500_dt_implicit_0.10', 1e-3), ('study500_rate_I3e-03', 3e-3),
        ('study500_rate_I1e-02', 1e-2)]
S = summary([os.path.join(runs, c + '.timeseries.csv') for c, _ in rate])
with open(os.path.join(here, 'rate.csv'), 'w') as f:
    w = csv.writer(f)
    w.writerow(['inertial_number_target', 'inertial_number_mean', 'peak_ratio_wall', 'peak_ratio_lw', 'eps1_peak_wall',
                'residual_ratio_wall', 'eps_v_max_pct', 'p_mean_kPa', 'p_sd_kPa', 'cpu_s', 'case'])
    for (c, I), s in zip(rate, S):
        w.writerow([I, s['inertial_number_mean'], s['peak_ratio_wall'], s['peak_ratio_lw'], s['eps1_peak_wall'],
                    s['residual_ratio_wall'], s['eps_v_max_pct'], s['p_mean_kPa'], s['p_sd_kPa'], times[c]['cpu_s'], c])
gp('rate', """set logscale x
set key top left
set xlabel 'inertial number I'
set ylabel 'peak sigma_1/sigma_3 (0.5 %% window)'
set title 'Rate study: 500 disks, p = 50 kPa, eps1 to 5 %%, same packing'
plot '%s/rate.csv' every ::1 using 2:3 with linespoints pt 7 ps 1.5 title 'walls', \\
     '' every ::1 using 2:4 with linespoints pt 5 ps 1.3 title 'Love-Weber', \\
     2.2 with lines dt 2 lc rgb '#888888' title 'paper 2.2'
""" % here)
# ---- time step / dashpot
dts = [('study500_dt_implicit_0.05', 0.05, 'implicit'), ('study500_dt_implicit_0.10', 0.10, 'implicit'),
       ('study500_dt_implicit_0.20', 0.20, 'implicit'), ('study500_dt_implicit_0.25', 0.25, 'implicit'),
       ('study500_dt_explicit_0.06', 0.06, 'explicit')]
S = summary([os.path.join(runs, c + '.timeseries.csv') for c, _, _ in dts])
with open(os.path.join(here, 'dt.csv'), 'w') as f:
    w = csv.writer(f)
    w.writerow(['dt_over_dtc', 'damping', 'peak_ratio_wall', 'peak_ratio_lw', 'residual_ratio_wall', 'eps_v_max_pct',
                'eps_v_end_pct', 'cpu_s', 'case'])
    for (c, fdt, dmp), s in zip(dts, S):
        w.writerow([fdt, dmp, s['peak_ratio_wall'], s['peak_ratio_lw'], s['residual_ratio_wall'], s['eps_v_max_pct'],
                    s['eps_v_end_pct'], times[c]['cpu_s'], c])
gp('dt', """set key bottom right
set xlabel 'dt / dt_c'
set ylabel 'peak sigma_1/sigma_3 (0.5 %% window)'
set y2label 'CPU s (500 disks, re-settle + 5 %% shear)'
set y2tics
set ytics nomirror
set xrange [0:0.3]
set title 'Time step: implicit dashpot 0.05-0.25 dt_c (limit 0.26), explicit dashpot at 0.06 dt_c (limit 0.068)'
plot '%s/dt.csv' every ::1 using (strcol(2) eq 'implicit' ? $1 : 1/0):3 with linespoints pt 7 ps 1.5 title 'implicit, walls', \\
     '' every ::1 using (strcol(2) eq 'implicit' ? $1 : 1/0):4 with linespoints pt 5 ps 1.3 title 'implicit, Love-Weber', \\
     '' every ::1 using (strcol(2) eq 'explicit' ? $1 : 1/0):3 with points pt 9 ps 2 title 'explicit dashpot, walls', \\
     '' every ::1 using 1:8 axes x1y2 with points pt 13 ps 1.3 title 'CPU s (right)'
""" % here)
fig3(os.path.join(root, 'calibration/data/dem/shear_p50_5651/shear_p50.timeseries.csv'), 'fig3_5651_smoothed', FIG3_TITLE)
# ---- the same rate / time-step cases on the 1500-disk packing (a second specimen)
cases = ['study1500_rate_I3e-03', 'study1500_rate_I1e-02', 'study1500_dt_implicit_0.05', 'study1500_dt_implicit_0.10',
         'study1500_dt_implicit_0.20', 'study1500_dt_implicit_0.25', 'study1500_dt_explicit_0.06']
cases = [c for c in cases if os.path.exists(os.path.join(runs, c + '.timeseries.csv'))]
S = summary([os.path.join(runs, c + '.timeseries.csv') for c in cases])
with open(os.path.join(here, 'study1500.csv'), 'w') as f:
    w = csv.writer(f)
    w.writerow(['case', 'inertial_number_mean', 'peak_ratio_wall', 'peak_ratio_lw', 'residual_ratio_wall', 'eps_v_max_pct',
                'p_sd_kPa', 'cpu_s'])
    for c, s in zip(cases, S):
        w.writerow([c, s['inertial_number_mean'], s['peak_ratio_wall'], s['peak_ratio_lw'], s['residual_ratio_wall'],
                    s['eps_v_max_pct'], s['p_sd_kPa'], times[c]['cpu_s']])
print('written: rve, rate, dt, fig3_5651_smoothed (.csv/.png/.gp), study1500.csv')
