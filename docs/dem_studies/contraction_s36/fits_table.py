#!/usr/bin/env python3
"""fits_s36.csv: the hardening of 1500-disk campaigns against the void ratio they are sheared from (session 36).

    python3 docs/dem_studies/contraction_s36/fits_table.py OUT.csv 'LABEL|DISKS|SEED|PREP_DEG|E_BOX|E_INTERIOR|CALIBRATION.json|COMMAND' ...

One row per calibration file (microplast-calibrate run's calibration.json): kappa, n, h_N with its interval, h_N and
the largest contraction of every constant-p run the fit used (fits.hardening_shear.runs, seed by seed: 50, 100,
200 kPa), the Cam-clay lambda and M; the void ratios at the start of the 50 kPa shear come from
contraction_s36_summary.csv (box and interior), the command is how the fit was made."""
import csv, json, sys

out, specs = sys.argv[1], sys.argv[2:]
rows = []
for spec in specs:
    label, disks, seed, prep, e_box, e_in, path, cmd = spec.split('|')
    j = json.load(open(path))
    m, c = j['microstructural'], j['modified_cam_clay']
    runs = j['fits']['hardening_shear']['runs']
    rows.append(dict(campaign=label, disks=disks, seed=seed, prep_friction_deg=prep, e_box_start_50kPa=e_box,
                     e_interior_start_50kPa=e_in, kappa='%.4f' % m['kappa']['value'], n='%.4f' % m['n']['value'],
                     h_N='%.4f' % m['h_N']['value'], h_N_ci95='%.3f %.3f' % tuple(m['h_N']['ci95']),
                     h_N_per_run_50_100_200_kPa_seed_by_seed=' '.join('%.3f' % r['h_N'] for r in runs),
                     eps_v_max_per_run_pct=' '.join('%.3f' % (100 * r['eps_v_max']) for r in runs),
                     mcc_lambda='%.5f' % c['lambda']['value'], mcc_M='%.4f' % c['M']['value'], command=cmd))
with open(out, 'w') as f:
    f.write('# python3 docs/dem_studies/contraction_s36/fits_table.py (session 36): the hardening (h_N, Cam-clay lambda) '
            'of 1500-disk campaigns against the void ratio they are sheared from; one isotropic + three constant-p runs '
            '(50, 100, 200 kPa) per seed; dense = the preparation at 25 deg whose interior came out densest\n')
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
