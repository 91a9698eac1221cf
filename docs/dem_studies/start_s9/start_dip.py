#!/usr/bin/env python3
"""Start of constant-p shearing, old against new start (session 9).
    python3 start_dip.py OUT_PREFIX LABEL=RUN_DIR [LABEL=RUN_DIR ...]
LABEL is '<start>_<disks>' (e.g. old_20000, new_20000); RUN_DIR holds <name>.timeseries.csv of a run of
scen.py (a hold at 50 kPa, then the shear stage). Writes
  OUT_PREFIX.csv        one row per run: lowest / highest row p, sigma_1, p_contact, Z in eps_1 <= 0.5 %,
                        the largest |p/p_target - 1|, the last eps_1 with p outside 5 % / 20 % of the
                        target ('' = none), the shear steps to the end of the stage,
  OUT_PREFIX_curves.csv eps_1 and p / p_target of every row of every run (eps_1 <= 0.5 %),
  OUT_PREFIX.png / .gp  p / p_target against eps_1, one panel per size, old dashed, new solid
                        (through gnuplot, like every figure of the project; its data OUT_PREFIX_<run>.dat
                        are the numbers of OUT_PREFIX_curves.csv)."""
import csv, glob, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from study_csv import rows_of, write_table  # noqa: E402

prefix, items = sys.argv[1], [a.split('=', 1) for a in sys.argv[2:]]
target, window = 50e3, 0.005
summary, curves = [], []
for label, d in items:
    ts = glob.glob(os.path.join(d, '*.timeseries.csv'))[0]
    rows = [{k: float(v) for k, v in r.items()} for r in rows_of(ts)]
    last = max(r['stage'] for r in rows)
    hold_end = max(r['step'] for r in rows if r['stage'] < last)
    sh = [r for r in rows if r['stage'] == last]
    w = [r for r in sh if r['eps_1'] <= window]

    def last_out(tol):
        out = [r['eps_1'] for r in w if abs(r['p'] / target - 1) > tol]
        return '%.5f' % out[-1] if out else ''
    start, disks = label.split('_', 1)
    summary.append(dict(run=label, start=start, disks=disks, rows=len(w),
                        min_p_kPa='%.1f' % (min(r['p'] for r in w) / 1e3), max_p_kPa='%.1f' % (max(r['p'] for r in w) / 1e3),
                        max_dev_pct='%.1f' % (100 * max(abs(r['p'] / target - 1) for r in w)),
                        min_sigma_1_kPa='%.1f' % (min(r['sigma_1'] for r in w) / 1e3),
                        min_p_contact_kPa='%.1f' % (min(r['p_contact'] for r in w) / 1e3),
                        min_Z='%.3f' % min(r['coordination'] for r in w),
                        eps1_last_out_5pct=last_out(0.05), eps1_last_out_20pct=last_out(0.2),
                        shear_steps='%d' % (sh[-1]['step'] - hold_end), eps1_end='%.5f' % sh[-1]['eps_1']))
    curves += [dict(run=label, start=start, disks=disks, eps_1='%.6f' % r['eps_1'], p_over_target='%.4f' % (r['p'] / target))
               for r in w]
command = 'python3 docs/dem_studies/start_s9/start_dip.py ' + ' '.join(sys.argv[1:])
write_table(prefix + '.csv', command, summary)
write_table(prefix + '_curves.csv', command, curves)
sizes = sorted({s['disks'] for s in summary}, key=int)
plots = []
for k, n in enumerate(sizes):
    p = []
    for start, style in (('old', "dt 2 lc rgb '#d62728'"), ('new', "dt 1 lc rgb '#1f77b4'")):
        lab = start + '_' + n
        if any(s['run'] == lab for s in summary):
            f = '%s_%s.dat' % (prefix, lab)
            with open(f, 'w') as o:
                o.writelines('%s %s\n' % (c['eps_1'], c['p_over_target']) for c in curves if c['run'] == lab)
            p.append("'%s' using ($1*100):2 with linespoints pt 7 ps 0.6 lw 2 %s title '%s start'" % (os.path.basename(f), style, start))
    plots.append("set title '%s disks'\nplot %s, 0.9 with lines dt 3 lc rgb '#888888' notitle, 1.1 with lines dt 3 lc rgb '#888888' notitle" % (n, ', '.join(p)))
gp = prefix + '.gp'
with open(gp, 'w') as o:
    o.write("set terminal pngcairo size 1400,900 font ',11'\nset output '%s.png'\n" % os.path.basename(prefix))
    o.write("set multiplot layout 2,2 title 'Start of constant-p shearing: p / p_{target} (row means of 1000 steps, p_{target} = 50 kPa), old vs new start'\n")
    o.write("set xlabel 'axial strain {/Symbol e}_1 (%)'\nset ylabel 'p / p_{target}'\nset yrange [0:1.3]\nset xrange [0:0.5]\nset grid\nset key bottom right\n")
    o.write('\n'.join(plots) + '\nunset multiplot\n')
subprocess.run(['gnuplot', os.path.basename(gp)], cwd=os.path.dirname(os.path.abspath(gp)), check=True)
print('\n'.join(','.join(str(s[k]) for k in summary[0]) for s in summary))
