#!/usr/bin/env python3
"""RVE study, isotropic preset (session 7, fixed servo): void ratio and coordination at the end of every
hold of each isotropic run, against the specimen size.

    python3 docs/dem_studies/rve_s7/holds.py OUT_PREFIX RUN_DIR [RUN_DIR ...]

RUN_DIR holds isotropic.elgp.csv and isotropic.timeseries.csv (microplast-dem --preset isotropic).
Writes OUT_PREFIX.csv (one row per hold: run, disks, seed, stage, p_kPa, e, Z; Z = the program's
coordination number, 2 C / N over all disks), OUT_PREFIX_summary.csv (per run: e and Z at 5 kPa and at
the 1 MPa hold, the compression e(5 kPa) - e(1 MPa), the plastic part of it after the 1000 -> 500 kPa
unloading, Z gain 5 kPa -> 1 MPa) and OUT_PREFIX.png (e - e0 and Z against p, lg axis, one curve per run)."""
import os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from study_csv import comment, rows_of, write_table  # noqa: E402

prefix, runs = sys.argv[1], sys.argv[2:]
rows, summary = [], []
for d in runs:
    ts, el = os.path.join(d, 'isotropic.timeseries.csv'), os.path.join(d, 'isotropic.elgp.csv')
    names = dict(s.split('=', 1) for s in comment(ts, 'stages').split())
    n, seed = int(comment(ts, 'n_particles')), int(comment(ts, 'seed'))
    run = os.path.basename(os.path.normpath(d))
    hold = {}
    for h in rows_of(el):
        st = names[str(int(float(h['stage'])))]
        if st == 'prep':
            continue
        hold[st] = h
        rows.append(dict(run=run, disks=n, seed=seed, stage=st, p_kPa='%.3f' % (float(h['p']) / 1e3),
                         e='%.6f' % float(h['e']), Z='%.4f' % float(h['coordination'])))
    e = lambda s: float(hold[s]['e'])
    z = lambda s: float(hold[s]['coordination'])
    summary.append(dict(run=run, disks=n, seed=seed, e_5kPa='%.5f' % e('iso_5kPa'), Z_5kPa='%.3f' % z('iso_5kPa'),
                        e_1MPa='%.5f' % e('iso_1000kPa'), Z_1MPa='%.3f' % z('iso_1000kPa'),
                        de_5kPa_1MPa='%.5f' % (e('iso_5kPa') - e('iso_1000kPa')),
                        de_plastic_after_unload_500kPa='%.5f' % (e('iso_5kPa') - e('unload_1000kPa_to_500kPa')),
                        dZ_5kPa_1MPa='%.3f' % (z('iso_1000kPa') - z('iso_5kPa'))))
cmd = 'docs/dem_studies/rve_s7/holds.py ' + ' '.join(sys.argv[1:])
write_table(prefix + '.csv', cmd, rows)
write_table(prefix + '_summary.csv', cmd, summary)
dat = prefix + '_plot.dat'
with open(dat, 'w') as f:  # one gnuplot block per run: p_kPa, e - e0, Z (loading holds only)
    for s in summary:
        f.write('# %s (%d disks, seed %d)\n' % (s['run'], s['disks'], s['seed']))
        e0 = float(s['e_5kPa'])
        for r in rows:
            if r['run'] == s['run'] and r['stage'].startswith('iso_'):
                f.write('%s %.6f %s\n' % (r['p_kPa'], float(r['e']) - e0, r['Z']))
        f.write('\n\n')
titles = ', '.join("'%s (%d)'" % (s['run'], s['disks']) for s in summary)
png = prefix + '.png'
gp = prefix + '.gp'
with open(gp, 'w') as f:
    f.write(f"""set terminal pngcairo size 1400,600 font ',11'
set output '{png}.tmp'
set termoption noenhanced
array T[{len(summary)}] = [{titles}]
set multiplot layout 1,2 title 'isotropic preset at the fixed servo: loading holds 5 kPa -> 1 MPa, by specimen size and seed'
set logscale x
set xrange [3:2000]
set grid
set key bottom left font ',9'
set xlabel 'p [kPa]'
set ylabel 'e - e(5 kPa)'
plot for [i=0:{len(summary) - 1}] '{dat}' index i using 1:2 with linespoints pt 7 ps 0.8 title T[i+1]
set key top left font ',9'
set ylabel 'coordination number Z (all disks)'
plot for [i=0:{len(summary) - 1}] '{dat}' index i using 1:3 with linespoints pt 7 ps 0.8 title T[i+1]
unset multiplot
""")
subprocess.run(['gnuplot', gp], check=True)
os.replace(png + '.tmp', png)
for s in summary:
    print(s)
