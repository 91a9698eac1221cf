#!/usr/bin/env python3
"""fabric.png from fabric_s4prep.csv (fabric.py): whole-box and interior void ratio at 5 kPa, contact
anisotropy a_c and interior coordination against the size.  python3 docs/dem_studies/rve_s5/plot_fabric.py
[CSV PNG TITLE] (session 7: docs/dem_studies/rve_s7/fabric_s7.csv docs/dem_studies/rve_s7/fabric_s7.png '...')"""
import csv, os, subprocess, sys
here = os.path.dirname(os.path.abspath(__file__))
src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, 'fabric_s4prep.csv')
png = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, 'fabric.png')
title = sys.argv[3] if len(sys.argv) > 3 else 'RVE size, session-4 preparation, constant p = 50 kPa (seed 1; 500 disks: seeds 1-3)'
rows = list(csv.DictReader(l for l in open(src) if not l.startswith('#')))
dat = os.path.splitext(png)[0] + '_plot.dat'
with open(dat, 'w') as f:
    for st in ('iso_5kPa_end', 'shear_eps1_0.0200', 'shear_eps1_0.0400', 'shear_end'):
        f.write('# %s\n' % st)
        for r in rows:
            if r['state'] == st:
                f.write('%s %s %s %s %s %s %s\n' % (r['n_particles'], r['e_box'], r['e_in'], r['a_c'], r['a_c_in'], r['Z_in'], r['sliding']))
        f.write('\n\n')
gp = os.path.splitext(png)[0] + '.gp'
open(gp, 'w').write(f"""set terminal pngcairo size 1500,500 font ',11'
set output '{png}'
set multiplot layout 1,3 title '{title}'
set logscale x; set xrange [300:30000]; set grid; set xlabel 'disks'
set ylabel 'void ratio at 5 kPa'; set key top right
plot '{dat}' index 0 using 1:2 with points pt 7 ps 1.4 title 'whole box', '' index 0 using 1:3 with points pt 5 ps 1.4 title 'interior (3 d from the walls)'
set ylabel 'contact anisotropy a_c'; set key bottom right; set yrange [0.1:0.32]
plot '{dat}' index 1 using 1:4 with points pt 7 ps 1.4 title 'eps_1 = 2 %', '' index 2 using 1:4 with points pt 5 ps 1.4 title '4 %', '' index 3 using 1:4 with points pt 9 ps 1.4 title '10 %', '' index 3 using 1:5 with points pt 4 ps 1.4 title '10 %, interior'
set ylabel 'interior coordination Z / sliding fraction x 10'; set autoscale y; set key bottom right
plot '{dat}' index 0 using 1:6 with points pt 7 ps 1.4 title 'Z interior, 5 kPa', '' index 1 using 1:6 with points pt 5 ps 1.4 title 'Z interior, eps_1 = 2 %', '' index 1 using 1:($7*10) with points pt 9 ps 1.4 title 'sliding x 10, 2 %'
unset multiplot
""")
subprocess.run(['gnuplot', gp], check=True)
