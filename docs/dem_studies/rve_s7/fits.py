#!/usr/bin/env python3
"""kappa and n against the specimen size at the fixed servo (session 7, RVE study): the project's
calibration script as it regenerates the embedded default (fit A of dt_rate/analyze.py:
calibration/analysis/regenerate_default.sh --dry-run, eq. (7) from the start at the shear pressure
50 kPa, eq. (8) from the 50 kPa snapshots) on each size/seed's isotropic + shear_p50 pair.

    python3 docs/dem_studies/rve_s7/fits.py --build BUILD --rve RUN_ROOT/rve --work DIR --commit C \
        [--out docs/dem_studies/rve_s7/fits_s7.csv] CASE ...

CASE is <disks>_s<seed>; RUN_ROOT/rve holds isotropic_<disks>_s<seed>/ and shear_p50_<disks>_s<seed>/
(run_s7.sh). BUILD: a calibration-ON build with microplast-calibrate. Writes the CSV (a, n, b_total,
kappa with 95 % intervals, eq. 7 points, status, fit wall seconds) and its PNG (kappa and n against
the size)."""
import argparse, os, subprocess, sys, time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(here), 'dt_rate'))
from analyze import fit_a  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument('--build', required=True)
ap.add_argument('--rve', required=True)
ap.add_argument('--work', required=True)
ap.add_argument('--commit', required=True)
ap.add_argument('--out', default=os.path.join(here, 'fits_s7.csv'))
ap.add_argument('cases', nargs='+')
a = ap.parse_args()
cols = ['case', 'disks', 'seed', 'kappa', 'kappa_lo', 'kappa_hi', 'n', 'n_lo', 'n_hi', 'a', 'a_lo', 'a_hi',
        'b_total', 'b_lo', 'b_hi', 'eq7_points', 'fit_status', 'fit_wall_s']
rows = []
for c in a.cases:
    disks, seed = int(c.split('_s')[0]), int(c.split('_s')[1])
    d = os.path.join(os.path.abspath(a.work), 'dem', c)  # the layout regenerate_default.sh --dem-dir reads
    os.makedirs(d, exist_ok=True)
    for p in ('isotropic', 'shear_p50'):
        link = os.path.join(d, '%s_%d' % (p, disks))
        if not os.path.lexists(link):
            os.symlink(os.path.abspath(os.path.join(a.rve, '%s_%d_s%d' % (p, disks, seed))), link)
    t = time.time()
    f = fit_a(os.path.abspath(a.build), d, os.path.join(os.path.abspath(a.work), 'fit', c), disks)
    f.update(case=c, disks=disks, seed=seed, fit_status=f['status'], fit_wall_s=time.time() - t,
             b_total=f.get('b'))
    rows.append(f)
    print(c, {k: f.get(k) for k in ('kappa', 'n', 'a', 'b_total', 'fit_status')}, flush=True)
fmt = lambda v: '' if v is None else ('%.6g' % v if isinstance(v, float) else str(v))
with open(a.out + '.tmp', 'w') as o:
    o.write('# made_with: microplast-calibrate of the snapshot of %s (regenerate_default.sh --dry-run --dem-dir '
            '<case> --disks N: eq. 7 from the start at 50 kPa, eq. 8 b_total from the 50 kPa snapshots; kappa = a/b); '
            'DEM runs: docs/dem_studies/rve_s7/run_s7.sh; docs/dem_studies/rve_s7/fits.py %s\n'
            % (a.commit, ' '.join(sys.argv[1:])))
    o.write(','.join(cols) + '\n')
    for r in rows:
        o.write(','.join(fmt(r.get(k)) for k in cols) + '\n')
os.replace(a.out + '.tmp', a.out)
base = os.path.splitext(a.out)[0]
csvname = os.path.basename(a.out)
with open(base + '.gp', 'w') as g:
    g.write(f"""set terminal pngcairo size 1300,560 font ',11'
set output '{os.path.basename(base)}.png.tmp'
set termoption noenhanced
set datafile separator ','
set multiplot layout 1,2 title 'kappa and n against the specimen size at the fixed servo (fit of regenerate_default.sh --dry-run, 95 % intervals)'
set logscale x
set xrange [350:30000]
set grid
set key top right font ',9'
set xlabel 'disks'
set ylabel 'kappa = a/b'
plot '{csvname}' every ::1 using ($2*(0.96+0.02*$3)):4:5:6 with yerrorbars pt 7 title 'per seed (x shifted by seed)', 0.813 dt 3 lc rgb 'red' title 'paper 0.813'
set ylabel 'n of eq. (7)'
plot '{csvname}' every ::1 using ($2*(0.96+0.02*$3)):7:8:9 with yerrorbars pt 7 title 'per seed (x shifted by seed)', 0.6 dt 3 lc rgb 'red' title 'paper 0.6'
unset multiplot
""")
subprocess.run(['gnuplot', os.path.basename(base) + '.gp'], check=True, cwd=os.path.dirname(base) or '.')
os.replace(base + '.png.tmp', base + '.png')
