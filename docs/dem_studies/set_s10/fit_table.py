#!/usr/bin/env python3
"""The parameter table of docs/calibration.md (session 10): calibration.json files side by side with the
95 % intervals the fit gives, and for the modified Cam-clay M and lambda (which the file gives without one)
an interval from the spread of the shear runs they average (Student t, n - 1 = 2 for three runs):
M = mean of fits.shear[].q_over_p_end, lambda = kappa_unloading + mean of
fits.hardening_shear.runs[].mcc_lambda_minus_kappa (docs/calibration.md, "Fits of section 4").
    python3 docs/dem_studies/set_s10/fit_table.py OUT.csv LABEL=calibration.json ...
(session 16: the functions are shared with set_s16/fit_table.py, which imports this file; the table is
written only when it runs as a script)"""
import json, math, os, statistics as st, sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from study_csv import write_table  # noqa: E402

T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262,
        10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145}


def vci(x):
    return (x['value'], x.get('ci95')) if isinstance(x, dict) else (x, None)


def spread(vals, offset=0.0):
    m = st.mean(vals) + offset
    h = T975[len(vals) - 1] * st.stdev(vals) / math.sqrt(len(vals))
    return m, [m - h, m + h]


def params(j):
    f, ms, mcc = j['fits'], j['microstructural'], j['modified_cam_clay']
    k_un = f['ncl']['kappa_unloading']
    return {
        'kappa': vci(ms['kappa']),
        'n (eq. 7)': vci(ms['n']),
        'a (eq. 7)': vci(f['eq7']['a']),
        'b_total (eq. 8)': vci(f['eq8']['b_total']),
        'h_N': vci(f['hardening_shear']['h_N']),
        'h_N per run (50/100/200 kPa)': (' / '.join('%.2f' % r['h_N'] for r in f['hardening_shear']['runs']), None),
        'K_ref (Pa)': vci(ms['K_ref']),
        'm_K': vci(ms['m_K']),
        'nu': vci(ms['nu']),
        'beta': vci(ms['beta']),
        'phi_cs (deg)': vci(ms['phi_cs_deg']),
        'MCC lambda': spread([r['mcc_lambda_minus_kappa'] for r in f['hardening_shear']['runs']], k_un),
        'MCC kappa': (mcc['kappa']['value'], None),
        'MCC M': spread([r['q_over_p_end'] for r in f['shear']]),
        'MCC M per run (q/p at the end)': (' / '.join('%.3f' % r['q_over_p_end'] for r in f['shear']), None),
        'MCC e_N': (mcc['e_N']['value'], None),
        'e0 (reference state)': vci(j['reference_state']['e0']),
        'R_peak (fit input, mean of the runs)': (f['peak']['R_peak'], None),
        'software_version': (j['provenance']['software_version'], None),
    }


fmt = lambda t: ('%.4g' % t) if isinstance(t, float) else str(t)


def table(out, script, args, params_of):
    """writes OUT (one row per parameter, a value and an interval column per LABEL=calibration.json of args)
    with the command line 'python3 <script> OUT args' and prints it"""
    cals = [(a.split('=', 1)[0], json.load(open(a.split('=', 1)[1]))) for a in args]
    tab = {lab: params_of(j) for lab, j in cals}
    rows = []
    for name in next(iter(tab.values())):
        r = {'parameter': name}
        for lab in tab:
            v, ci = tab[lab][name]
            r[lab] = fmt(v)
            r[lab + ' ci95'] = '[%s, %s]' % (fmt(ci[0]), fmt(ci[1])) if ci else ''
        rows.append(r)
    write_table(out, 'python3 %s %s %s' % (script, out, ' '.join(args)), rows)
    for r in rows:
        print(' | '.join(str(v) for v in r.values()))


if __name__ == '__main__':
    table(sys.argv[1], 'docs/dem_studies/set_s10/fit_table.py', sys.argv[2:], params)
