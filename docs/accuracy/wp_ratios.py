#!/usr/bin/env python3
"""Explicit substepping's cost against implicit's at equal stress error, from the work-precision CSVs.

    python3 docs/accuracy/wp_ratios.py [DIR]        (DIR default docs/accuracy)

For every wp_*.csv: the explicit run at STOL 1e-4 and 10 load steps (the chart's explicit rows; with
the consistent tangent its stress error is set by the load steps, not by STOL; with the continuum
tangent the host's cuts refine the steps, so STOL matters there) against implicit backward Euler at
the same stress error, implicit's CPU interpolated log-log in its stress error between its step
counts (5, 20, 100, 500). Both tangent requests: consistent (cpu_s, error_stress; what a UMAT host
pays) and continuum (*_continuum). Implicit returns the same matrix for both requests, so its two
CPU columns time the same work: the smaller of the two is used (the timings differ by up to 2.3x at
500 steps on the cyclic paths, which makes the cyclic ratios the least certain). Ratios below 20 are
printed with one decimal. Paths where implicit is exact (isotropic) have no such ratio.
"""
import csv
import glob
import math
import os
import sys


def rows_of(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith('#')))


def ratio(rows, error_col, cpu_col, completed_col):
    imp = sorted((float(r['error_stress']), min(float(r['cpu_s']), float(r['cpu_s_continuum']))) for r in rows
                 if r['integrator'] == '0' and r['completed'] == '1')
    ex = [r for r in rows if r['integrator'] == '1' and abs(float(r['stol']) - 1e-4) < 1e-12
          and r['steps'] == '10' and r[completed_col] == '1']
    if not ex:
        return 'no explicit STOL 1e-4 / 10-step run'
    e, c = float(ex[0][error_col]), float(ex[0][cpu_col])
    for (e1, c1), (e2, c2) in zip(imp, imp[1:]):
        if e1 <= e <= e2 and e1 > 0:
            t = (math.log(e) - math.log(e1)) / (math.log(e2) - math.log(e1))
            ci = math.exp(math.log(c1) + t * (math.log(c2) - math.log(c1)))
            q = c / ci
            return (f'explicit {100 * e:.3g} % in {1e3 * c:.3g} ms, implicit {1e3 * ci:.3g} ms: '
                    + (f'{q:.0f}x' if q >= 20 else f'{q:.1f}x'))
    return f'explicit error {e:.3g} outside implicit\'s range {imp[0][0]:.3g}-{imp[-1][0]:.3g}'


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else 'docs/accuracy'
    for path in sorted(glob.glob(os.path.join(folder, 'wp_*.csv'))):
        rows = rows_of(path)
        print(f'{os.path.basename(path)}: consistent: {ratio(rows, "error_stress", "cpu_s", "completed")}; '
              f'continuum: {ratio(rows, "error_stress_continuum", "cpu_s_continuum", "completed_continuum")}')


if __name__ == '__main__':
    main()
