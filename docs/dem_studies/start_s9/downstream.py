#!/usr/bin/env python3
"""Old against new start of shearing, 5651 disks to eps_1 = 10 % (session 9):
    python3 downstream.py OUT.csv old=RUN_DIR:CAL_DIR new=RUN_DIR:CAL_DIR
RUN_DIR: a run of calibration/data/dem/shear_p50_5651/shear_p50_from_iso.json (time series + contact
snapshots); CAL_DIR: the --work folder of 'regenerate_default.sh --set s6 --dry-run --dem-dir D' where D is
calibration/data/dem with shear_p50_5651_s6 replaced by that run (README.md). One row per start: the
summarize.py numbers (0.5 % window), the lowest p in eps_1 <= 0.5 %, Z and a_c of the q/p snapshots,
kappa, n, eq. (8) b_total and h_N of the fit."""
import csv, glob, io, json, math, os, subprocess, sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(here))
from study_csv import rows_of, write_table  # noqa: E402

out, rows = sys.argv[1], []
for arg in sys.argv[2:]:
    tag, dirs = arg.split('=', 1)
    run, cal = dirs.split(':')
    ts = glob.glob(os.path.join(run, '*.timeseries.csv'))[0]
    summ = next(csv.DictReader(io.StringIO(subprocess.run(
        [sys.executable, os.path.join(os.path.dirname(here), 'summarize.py'), ts], capture_output=True, text=True,
        check=True).stdout)))
    r = [{k: float(v) for k, v in x.items()} for x in rows_of(ts)]
    last = max(x['stage'] for x in r)
    sh = [x for x in r if x['stage'] == last]
    hold_end = max(x['step'] for x in r if x['stage'] < last)
    w = [x for x in sh if x['eps_1'] <= 0.005]
    lo = min(w, key=lambda x: x['p'])
    row = dict(start=tag, min_p_kPa='%.1f' % (lo['p'] / 1e3), eps1_min_p='%.5f' % lo['eps_1'],
               min_p_contact_kPa='%.1f' % (min(x['p_contact'] for x in w) / 1e3),
               min_Z='%.3f' % min(x['coordination'] for x in w), shear_steps='%d' % (sh[-1]['step'] - hold_end))
    for k in ('p_sd_kPa', 'peak_ratio_wall', 'eps1_peak_wall', 'peak_ratio_lw', 'eps1_peak_lw', 'residual_ratio_wall',
              'residual_ratio_lw', 'eps_v_max_pct', 'eps1_at_eps_v_max', 'eps_v_end_pct'):
        row[k] = summ[k]
    for f in sorted(glob.glob(os.path.join(run, '*shear_eps1_*_qp*.contacts.csv'))):
        lines = open(f).read().splitlines()
        meta = {l[2:].split(':', 1)[0]: l.split(':', 1)[1].strip() for l in lines if l.startswith('# ') and ':' in l}
        c = list(csv.DictReader(l for l in lines if not l.startswith('#')))
        cs = sum(math.cos(2 * math.radians(float(x['alpha_deg']))) for x in c) / len(c)
        sn = sum(math.sin(2 * math.radians(float(x['alpha_deg']))) for x in c) / len(c)
        lev = f.split('_qp')[1][:4]
        row['qp%s_eps1' % lev] = '%.5f' % float(meta['eps_1'])
        row['qp%s_Z' % lev] = '%.3f' % (2 * len(c) / int(meta['n_particles']))
        row['qp%s_a_c' % lev] = '%.4f' % (2 * math.hypot(cs, sn))
    j = json.load(open(os.path.join(cal, 'out', 'calibration.json')))
    ms = j['microstructural']
    row.update(kappa='%.4f' % ms['kappa']['value'], kappa_ci='%.3f..%.3f' % tuple(ms['kappa']['ci95']),
               n='%.4f' % ms['n']['value'], eq8_b_total='%.5f' % j['fits']['eq8']['b_total']['value'],
               h_N='%.3f' % j['fits']['hardening_shear']['h_N']['value'])
    rows.append(row)
write_table(out, 'python3 docs/dem_studies/start_s9/downstream.py ' + ' '.join(sys.argv[1:]), rows)
print(open(out).read())
