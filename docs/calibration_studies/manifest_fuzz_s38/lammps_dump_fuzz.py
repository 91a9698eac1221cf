#!/usr/bin/env python3
"""Session 38: every number of tests/analysis/data/small.{local,atoms}.dump set in turn to nan, inf, -1, 0, 1e300,
-1e300, 2.5, 1e9, 'abc', '' and imported (`microplast-calibrate import-lammps`).

usage: lammps_dump_fuzz.py BUILD_DIR SOURCE_DIR   (~8 s, 910 runs)
Prints DEFECT for an exit other than 0 or 2, a refusal naming no field or writing a file, NaN / inf written;
ACCEPTED for exit 0; last line: the exit codes counted ({2: 547, 0: 363} in session 38; {2: 556, 0: 354} since
session 39, whose importer refuses an id that is not an integer: the 9 runs that wrote an id 2.5).
"""
import subprocess, os, re, shutil, glob, sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'scripts'))
from fuzz_common import NON_FINITE, leaves, run  # noqa: E402
C = sys.argv[1] + '/calibration/analysis/microplast-calibrate'
root = sys.argv[2]
W = sys.argv[3] if len(sys.argv) > 3 else '/tmp/lammps_dump_fuzz'; shutil.rmtree(W, ignore_errors=True); os.makedirs(W)
L = open(root + '/tests/analysis/data/small.local.dump').read().splitlines()
A = open(root + '/tests/analysis/data/small.atoms.dump').read().splitlines()
vals = ['nan', 'inf', '-1', '0', '1e300', 'abc', '', '2.5', '1e9', '-1e300']
st = {}
def try_case(name, l, a):
    lf, af = W + '/l.dump', W + '/a.dump'
    open(lf, 'w').write('\n'.join(l) + '\n'); open(af, 'w').write('\n'.join(a) + '\n')
    for f in glob.glob(W + '/o.*'): os.remove(f)
    rc, err = run([C, 'import-lammps', '--local', lf, '--particles', af, '--out', W + '/o'], timeout=60)
    st[rc] = st.get(rc, 0) + 1
    outs = glob.glob(W + '/o.*')
    bad = None
    if rc not in (0, 2): bad = f'rc {rc}'
    elif rc == 2 and "field '" not in err: bad = 'refusal names no field'
    elif rc == 2 and outs: bad = 'refusal wrote ' + ' '.join(outs)
    elif rc == 0:
        for g in outs:
            if NON_FINITE.search(open(g).read()): bad = 'NaN/inf in ' + g
    if bad or rc == 0: print(('DEFECT ' if bad else 'ACCEPTED ') + f'{name} rc {rc} {bad or ""} | {err.splitlines()[-1][:200] if err else ""}')
for fname, lines in (('local', L), ('atoms', A)):
    for i, line in enumerate(lines):
        if line.startswith('ITEM'): continue
        toks = line.split()
        for t in range(len(toks)):
            for v in vals:
                nt = list(toks); nt[t] = v
                m = list(lines); m[i] = ' '.join(nt)
                try_case(f'{fname} line {i+1} tok {t+1} = {v!r}', m if fname == 'local' else L, A if fname == 'local' else m)
print(st)
