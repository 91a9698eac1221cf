#!/usr/bin/env python3
"""e - lg p of the 5651-disk isotropic run (calibration/data/dem/isotropic_5651): slope per
interval, apparent bulk modulus K = (1 + e) dp / (-de), and the curve a linear elastic
specimen of constant K would draw on the same lg p axis (the 'knee' of a linear e - p law).
Writes elgp_5651.csv, elgp_5651_slopes.csv and elgp_5651.png (gnuplot) next to this file.
    python3 docs/dem_studies/elgp_5651.py"""
import csv, math, os, subprocess
here = os.path.dirname(os.path.abspath(__file__))
root = os.path.abspath(os.path.join(here, '..', '..'))
src = os.path.join(root, 'calibration/data/dem/isotropic_5651/isotropic.elgp.csv')
rows = [r for r in csv.DictReader(l for l in open(src) if not l.startswith('#'))]
pts = [(float(r['p']), float(r['e']), int(float(r['stage']))) for r in rows][1:]  # skip the preparation end
# the loading branch: holds at increasing p (unload/reload stages excluded)
names = ['iso_5kPa', 'iso_10kPa', 'iso_20kPa', 'iso_50kPa', 'iso_100kPa', 'unload', 'reload', 'iso_200kPa', 'iso_400kPa',
         'unload', 'reload', 'iso_700kPa', 'iso_1000kPa', 'unload', 'reload']
load = [pts[i] for i in (0, 1, 2, 3, 4, 7, 8, 11, 12)]
e0, p0 = load[0][1], load[0][0]
with open(os.path.join(here, 'elgp_5651_slopes.csv'), 'w') as f:
    w = csv.writer(f)
    w.writerow(['p_from_kPa', 'p_to_kPa', 'minus_de_per_decade', 'apparent_K_MPa'])
    Ks = []
    for (pa, ea, _), (pb, eb, _) in zip(load, load[1:]):
        s = -(eb - ea) / math.log10(pb / pa)
        K = (1 + ea) * (pb - pa) / (ea - eb)
        Ks.append(K)
        w.writerow(['%.1f' % (pa / 1e3), '%.1f' % (pb / 1e3), '%.4g' % s, '%.4g' % (K / 1e6)])
K_ref = sorted(Ks)[len(Ks) // 2]  # median apparent modulus
with open(os.path.join(here, 'elgp_5651.csv'), 'w') as f:
    w = csv.writer(f)
    w.writerow(['p_kPa', 'e', 'stage', 'e_linear_elastic_K_median'])
    for p, e, st in pts:
        w.writerow(['%.4f' % (p / 1e3), '%.8f' % e, st, '%.8f' % (e0 - (1 + e0) * (p - p0) / K_ref)])
gp = """set terminal pngcairo size 1000,700 font ',12'
set output '%s/elgp_5651.png'
set datafile separator ','
set logscale x
set key bottom left
set xlabel 'p [kPa]'
set ylabel 'void ratio e'
set title 'Isotropic compression, 5651 disks: DEM holds vs. a linear elastic specimen (K = %.0f MPa)'
plot '%s/elgp_5651.csv' every ::1 using 1:2 with linespoints pt 7 lc rgb '#cc0000' title 'DEM holds (loading, unload-reload)', \\
     '' every ::1 using 1:4 with lines lw 2 dt 2 lc rgb '#333333' title 'e0 - (1+e0) (p - p0)/K, constant K'
""" % (here, K_ref / 1e6, here)
open(os.path.join(here, 'elgp_5651.gp'), 'w').write(gp)
subprocess.run(['gnuplot', os.path.join(here, 'elgp_5651.gp')], check=True)
print('median apparent K = %.0f MPa' % (K_ref / 1e6))
for r in csv.reader(open(os.path.join(here, 'elgp_5651_slopes.csv'))): print(', '.join(r))
