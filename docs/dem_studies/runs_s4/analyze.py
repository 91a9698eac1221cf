#!/usr/bin/env python3
"""RVE summary of preset runs (session 4: the wall law of 196e1e6; session 7: the fixed servo of
3fa613a, --out docs/dem_studies/rve_s7 --tag s7): preparation overshoot, e0/Z at 5 kPa, and the
shear summary (summarize.py, 0.5 % window) of every preset run of run_preset.sh under RUN_ROOT.

    python3 docs/dem_studies/runs_s4/analyze.py RUN_ROOT [--out DIR --tag TAG --compare TAG --head TEXT]

For each RUN_ROOT/<run>/ (shear_p50_<N>_s<seed>, isotropic_<N>_s<seed>, ...):
  - copies <name>.timeseries.csv and <name>.elgp.csv to DIR/<run>/ (small files; the
    contact snapshots stay in RUN_ROOT; files that are symbolic links, e.g. to a committed data set,
    are not copied),
  - DIR/prep_wall.csv: disks, seed, overshoot = largest row mean stress of the preparation stage once the
    approach has started (e <= 0.35; before it the wall stress is the kinetic pressure of the gas),
    e0, Z at the end of the 5 kPa hold, preparation steps, CPU share of the preparation (CPU of the run
    x preparation steps / all steps: an estimate), run CPU and wall seconds,
  - DIR/rve_TAG.csv (the columns of ../rve.csv + overshoot_kPa, eps1_end, commit) and the TAG rows of
    ../rve.csv (run column 'TAG: ...'; the other rows kept as they are),
  - DIR/rve_TAG.png/.gp: peak and residual sigma1/sigma3 and e0 against the size, the rows of
    ../rve.csv tagged --compare (default: the untagged session-2/3 rows) against TAG.
Defaults (session 4): DIR docs/dem_studies/runs_s4, TAG s4.
A run still in progress is summarised up to its last written row (eps1_end says how far)."""
import argparse, csv, glob, io, os, shutil, subprocess, sys

studies = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ap = argparse.ArgumentParser()
ap.add_argument('root')
ap.add_argument('--out', default=os.path.join(studies, 'runs_s4'))
ap.add_argument('--tag', default='s4')
ap.add_argument('--compare', default='', help="tag of the rve.csv rows drawn against TAG's ('': untagged rows)")
ap.add_argument('--head', default='session-4 preparation (approach at 0.041 m/s from e <= 0.35, no servo windup)')
args = ap.parse_args()
here, root, tag = os.path.abspath(args.out), args.root, args.tag


sys.path.insert(0, studies)
from study_csv import comment, preparation, rows_of  # noqa: E402


prep_rows, rve_rows = [], []
for d in sorted(glob.glob(os.path.join(root, '*'))):
    run = os.path.basename(d)
    ts = glob.glob(os.path.join(d, '*.timeseries.csv'))
    if not ts:
        continue
    ts = ts[0]
    name = os.path.basename(ts)[:-len('.timeseries.csv')]
    el = os.path.join(d, name + '.elgp.csv')
    os.makedirs(os.path.join(here, run), exist_ok=True)
    for f in (ts, el):
        if os.path.exists(f) and not os.path.islink(f):  # a linked file is committed data elsewhere
            shutil.copyfile(f, os.path.join(here, run, os.path.basename(f)))
    for f in ('time.txt', 'commit.txt'):
        if os.path.exists(os.path.join(d, f)):
            shutil.copyfile(os.path.join(d, f), os.path.join(here, run, f))
    r = rows_of(ts)
    n = int(comment(ts, 'n_particles') or 0)
    seed = int(comment(ts, 'seed') or 0)
    stage = [int(float(x['stage'])) for x in r]
    prep, over = preparation(r)
    prep_steps = int(float(prep[-1]['step'])) if prep else 0
    holds = rows_of(el) if os.path.exists(el) else []
    e0 = z0 = ''
    if len(holds) > 1:  # holds[0]: end of the preparation, holds[1]: the 5 kPa hold
        e0, z0 = '%.5f' % float(holds[1]['e']), '%.3f' % float(holds[1]['coordination'])
    # time.txt: '%U %S %e' lines of /usr/bin/time -a (a killed run adds 'Command terminated by signal N')
    tt = open(os.path.join(d, 'time.txt')).read() if os.path.exists(os.path.join(d, 'time.txt')) else ''
    nums = [l.split() for l in tt.splitlines() if len(l.split()) == 3 and l.split()[0][0].isdigit()]
    killed = 'terminated' in tt
    finished = bool(nums) and not killed
    cpu = sum(float(x[0]) + float(x[1]) for x in nums) if nums else float('nan')
    wall = sum(float(x[2]) for x in nums) if nums else float('nan')
    steps = int(float(r[-1]['step']))
    commit = open(os.path.join(d, 'commit.txt')).read().strip().replace('microplast-dem-', '') if os.path.exists(os.path.join(d, 'commit.txt')) else ''
    prep_rows.append(dict(disks=n, seed=seed, run=run, overshoot_kPa='%.2f' % (over / 1e3), e0_5kPa=e0, Z_5kPa=z0,
                          prep_steps=prep_steps, prep_cpu_s_est='%.0f' % (cpu * prep_steps / steps) if nums else '',
                          run_cpu_s='%.1f' % cpu if nums else '', run_wall_s='%.1f' % wall if nums else '',
                          finished=finished, commit=commit))
    if name.startswith('shear') and max(stage) >= 4:
        out = subprocess.run([sys.executable, os.path.join(studies, 'summarize.py'), ts], capture_output=True, text=True).stdout
        s = next(csv.DictReader(io.StringIO(out)))
        rve_rows.append(dict(n_particles=n, seed=seed, e0_5kPa=e0, Z_5kPa=z0, peak_ratio_wall=s['peak_ratio_wall'],
                             peak_ratio_lw=s['peak_ratio_lw'], eps1_peak_wall=s['eps1_peak_wall'],
                             residual_ratio_wall=s['residual_ratio_wall'], eps_v_max_pct=s['eps_v_max_pct'],
                             eps_v_end_pct=s['eps_v_end_pct'], p_sd_kPa=s['p_sd_kPa'],
                             cpu_s='%.1f' % cpu if finished else '', wall_s='%.1f' % wall if finished else '',
                             run='%s: %s (preset %s; preparation of %s%s)' % (tag, run, name, commit,
                                 '' if finished else '; in progress at eps1 = ' + s['eps1_end']),
                             overshoot_kPa='%.2f' % (over / 1e3), eps1_end=s['eps1_end'], commit=commit))


def write(path, rows, head):
    with open(path, 'w') as f:
        f.write(head)
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


head = '# %s; docs/dem_studies/runs_s4/analyze.py %s\n' % (args.head, ' '.join(sys.argv[1:]))
tagged = lambda x, t: x['run'].startswith(t + ':') if t else ':' not in x['run'].split(' ')[0]
if prep_rows:
    write(os.path.join(here, 'prep_wall.csv'), prep_rows, head)
if rve_rows:
    write(os.path.join(here, 'rve_%s.csv' % tag), rve_rows, head)
    rve = os.path.join(studies, 'rve.csv')
    old = [x for x in csv.DictReader(open(rve)) if not tagged(x, tag)]
    cols = list(old[0].keys())
    with open(rve, 'w') as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(old)
        w.writerows({k: x[k] for k in cols} for x in rve_rows)
    # figure: the --compare rows of rve.csv (session 3: the untagged ones) against TAG's
    ref = args.compare or 's3'
    s3 = os.path.join(here, 'rve_%s_points.csv' % ref)
    with open(s3, 'w') as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(x for x in old if tagged(x, args.compare))
    s4 = os.path.join(here, 'rve_%s.csv' % tag)
    gp = os.path.join(here, 'rve_%s.gp' % tag)
    open(gp, 'w').write(f"""set terminal pngcairo size 1400,600 font ',11'
set output '{here}/rve_{tag}.png'
set datafile separator ','
set multiplot layout 1,2 title 'RVE size at p = 50 kPa (walls): {ref} (open) against {tag} (filled)'
set logscale x
set xrange [300:30000]
set grid
set key bottom right
set xlabel 'disks'
set ylabel 'sigma_1/sigma_3 (0.5 % window, walls)'
set yrange [1.5:2.35]
plot '{s3}' every ::1 using 1:5 with points pt 6 ps 1.5 lc rgb '#1f77b4' title 'peak, {ref}', \\
     '{s4}' every ::1 using 1:5 with points pt 7 ps 1.5 lc rgb '#1f77b4' title 'peak, {tag}', \\
     '{s4}' every ::1 using 1:6 with points pt 5 ps 1.2 lc rgb '#9467bd' title 'peak Love-Weber, {tag}', \\
     '{s3}' every ::1 using 1:8 with points pt 8 ps 1.3 lc rgb '#d62728' title 'residual (last 2 %), {ref}', \\
     '{s4}' every ::1 using 1:8 with points pt 9 ps 1.3 lc rgb '#d62728' title 'residual (last 2 %), {tag}', \\
     2.2 with lines dt 2 lc rgb '#888888' title 'paper peak 2.2'
set ylabel 'void ratio e0 at 5 kPa'
set yrange [0.2:0.275]
set key top right
plot '{s3}' every ::1 using 1:3 with points pt 6 ps 1.5 lc rgb '#2ca02c' title 'e0, {ref}', \\
     '{s4}' every ::1 using 1:3 with points pt 7 ps 1.5 lc rgb '#2ca02c' title 'e0, {tag}', \\
     0.2685 with lines dt 2 lc rgb '#888888' title 'paper e0 0.2685'
unset multiplot
""")
    subprocess.run(['gnuplot', gp], check=False)
for x in prep_rows:
    print(x)
