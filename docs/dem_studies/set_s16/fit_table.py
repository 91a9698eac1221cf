#!/usr/bin/env python3
"""The parameter table of docs/calibration.md, session 16: set_s10/fit_table.py's table (its functions, imported)
for any number of shear runs. The per-run rows of h_N and M become the mean over the runs at each pressure
(with the number of runs), the M and lambda intervals are the file's when it has them (session 16 on; else
set_s10's from the spread), and two rows are added: the Love-Weber peak and the number of shear runs.
    python3 docs/dem_studies/set_s16/fit_table.py OUT.csv LABEL=calibration.json ..."""
import importlib.util, os, statistics as st, sys

HERE = os.path.dirname(os.path.abspath(__file__))
_spec = importlib.util.spec_from_file_location("fit_table_s10", os.path.join(HERE, "../set_s10/fit_table.py"))
s10 = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(s10)


def per_p(runs, key, fmt_):
    """the mean of key over the runs at each pressure (rounded to 10 kPa), '/'-joined in order of p"""
    g = {}
    for r in runs:
        g.setdefault(round(r['p'] / 1e4) * 10, []).append(r[key])
    return ' / '.join(fmt_ % st.mean(v) + ('' if len(v) == 1 else ' (%d)' % len(v)) for _, v in sorted(g.items()))


def with_file_ci(value_ci, param):
    """the (value, ci) of s10.spread() with the file's interval when the parameter has one"""
    return (value_ci[0], param.get('ci95') or value_ci[1])


def params(j):
    f, mcc = j['fits'], j['modified_cam_clay']
    rows = {}
    for name, v in s10.params(j).items():
        if name == 'h_N per run (50/100/200 kPa)':
            rows['h_N per pressure (50/100/200 kPa; runs)'] = (per_p(f['hardening_shear']['runs'], 'h_N', '%.2f'), None)
        elif name == 'MCC lambda':
            rows[name] = with_file_ci(v, mcc['lambda'])
        elif name == 'MCC M':
            rows[name] = with_file_ci(v, mcc['M'])
        elif name == 'MCC M per run (q/p at the end)':
            rows['MCC M per pressure (q/p at the end; runs)'] = (per_p(f['shear'], 'q_over_p_end', '%.3f'), None)
        else:
            rows[name] = v
        if name == 'R_peak (fit input, mean of the runs)':
            rows['R_peak_contact (Love-Weber, mean of the runs)'] = (f['peak'].get('R_peak_contact', float('nan')), None)
            rows['shear runs'] = (len(f['shear']), None)
    return rows


if __name__ == '__main__':
    s10.table(sys.argv[1], 'docs/dem_studies/set_s16/fit_table.py', sys.argv[2:], params)
