#!/usr/bin/env python3
"""Session 38: one value of the committed shear_p50 DEM series (first, middle, last row of its shear stage; the
columns `compare` reads) mutated at a time, then `microplast-point compare --dem` on it (-n 40).

usage: dem_series_fuzz.py BUILD_DIR [WORK_DIR]   (~5 s, 153 runs)
Prints each case with its exit; DEFECT for an exit other than 0, 1, 2, a refusal naming no field or writing
into OUT, NaN / inf in an accepted run's files; last line: the exit codes counted.
"""
import subprocess, os, re, shutil, glob, sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'scripts'))
from fuzz_common import NON_FINITE, demo_base, leaves, run, set_path  # noqa: E402
root = os.path.dirname(os.path.abspath(__file__)) + '/../../..'
B = os.path.join(sys.argv[1], 'material/driver/microplast-point')
F = os.path.join(root, 'calibration/data/default_calibration.json')
SRC = os.path.join(root, 'calibration/data/dem/shear_p50_5651_s15/shear_p50.timeseries.csv')
W = sys.argv[2] if len(sys.argv) > 2 else '/tmp/dem_series_fuzz'
shutil.rmtree(W, ignore_errors=True); os.makedirs(W)
lines = open(SRC).read().splitlines()
hi = next(i for i, l in enumerate(lines) if not l.startswith('#'))
cols = lines[hi].split(',')
# rows of the shear stage
stage_col = cols.index('stage')
shear_rows = [i for i in range(hi + 1, len(lines)) if lines[i].split(',')[stage_col] == lines[-1].split(',')[stage_col]]
targets = ['eps_1', 'eps_v', 'stress_ratio', 'p', 'stage']
vals = ['nan', 'inf', '-inf', '1e300', '-1e300', '-1', '0', 'abc', '', '1e-300']
st = {}
def try_case(name, L):
    f = W + '/dem.csv'; open(f, 'w').write('\n'.join(L) + '\n')
    out = W + '/out'; shutil.rmtree(out, ignore_errors=True)
    rc, err = run([B, 'compare', '--dem', f, '-f', F, '-n', '40', '-d', out, '--no-png', '-q'], timeout=120)
    st[rc] = st.get(rc, 0) + 1
    bad = None
    if rc not in (0, 1, 2): bad = f'rc {rc}'
    elif rc == 2 and "field '" not in err: bad = 'refusal names no field'
    elif rc == 2 and os.path.exists(out) and os.listdir(out): bad = 'refusal wrote into OUT'
    elif rc == 0:
        for g in glob.glob(out + '/**/*', recursive=True):
            if os.path.isfile(g) and NON_FINITE.search(open(g, errors='replace').read()): bad = 'NaN/inf in ' + g; break
    print(('DEFECT ' if bad else '') + f'{name} rc {rc} {bad or ""} | {err.splitlines()[-1][:200] if err else ""}')
for c in targets:
    ci = cols.index(c)
    for which in ('first', 'middle', 'last'):
        ri = {'first': shear_rows[0], 'middle': shear_rows[len(shear_rows) // 2], 'last': shear_rows[-1]}[which]
        for v in vals:
            L = list(lines); cells = L[ri].split(','); cells[ci] = v; L[ri] = ','.join(cells)
            try_case(f'{c}[{which}]={v}', L)
try_case('one shear row', lines[:shear_rows[0] + 1])
try_case('no rows', lines[:hi + 1])
try_case('missing eps_v column', [','.join(x for k, x in enumerate(l.split(',')) if k != cols.index('eps_v')) if not l.startswith('#') else l for l in lines])
print(st)
