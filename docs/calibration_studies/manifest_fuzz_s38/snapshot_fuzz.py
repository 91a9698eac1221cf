#!/usr/bin/env python3
"""Session 38: one value of a contact snapshot (a row's cell, or a header number) mutated at a time, then
`microplast-calibrate fabric SNAPSHOT --out OUT` on it.

usage: snapshot_fuzz.py BUILD_DIR [WORK_DIR]   (~30 s; the snapshot: the `demo` preset's 5 kPa hold at 60 disks)
Prints DEFECT for an exit other than 0 or 2, a refusal naming no field or leaving files in OUT, NaN / inf in an
accepted run's output; ACCEPTED for exit 0; last line: the exit codes counted ({2: 87, 0: 98} in session 38;
{2: 88, 0: 97} since session 39, whose reader refuses the repeated row, 'dup row').
"""
import subprocess, os, re, shutil, glob, sys, json
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'scripts'))
from fuzz_common import NON_FINITE, demo_base, leaves, run, set_path  # noqa: E402
build = sys.argv[1]
work = sys.argv[2] if len(sys.argv) > 2 else '/tmp/snapshot_fuzz'
C = os.path.join(build, 'calibration/analysis/microplast-calibrate')
D = os.path.join(build, 'calibration/dem/microplast-dem')
os.makedirs(work, exist_ok=True)
demo, base_dir = demo_base(D, work)
W = os.path.join(work, 'cf'); shutil.rmtree(W, ignore_errors=True); os.makedirs(W)
base = open(os.path.join(base_dir, 'demo_iso_5kPa_end.contacts.csv')).read().splitlines()
hdr_idx = next(i for i, l in enumerate(base) if l.startswith('id_i'))
row = hdr_idx + 1
cols = base[hdr_idx].split(',')
vals = ['nan', 'inf', '-inf', '1e300', '-1', '0', '-1e300', 'abc', '', '1e-300', '360', '-180', '1e9', '0.5', '2', '7.5']
cases = []
for ci, c in enumerate(cols):
    for v in vals:
        cells = base[row].split(','); cells[ci] = v
        cases.append((f'{c}={v}', {row: ','.join(cells)}))
for key in ['sigma_1', 'sigma_3', 'sigma_1_contact', 'sigma_3_contact', 'box', 'n_particles', 'e', 'eps_1', 'label', 'boundary', 'stage']:
    i = next((k for k, l in enumerate(base) if l.startswith('# ' + key + ':')), None)
    if i is None: continue
    for v in ['nan', '-1', '0', 'abc', '1e300', '']:
        cases.append((f'#{key}={v}', {i: f'# {key}: {v}'}))
cases += [('no rows', 'norows'), ('header only', 'hdronly'), ('extra column', 'extracol'), ('missing column', 'misscol'), ('dup row', 'dup'),
          ('self contact', 'self'), ('id beyond n', 'bigid')]
st = {}
for name, mod in cases:
    lines = list(base)
    if isinstance(mod, dict):
        for k, t in mod.items(): lines[k] = t
    elif mod == 'norows': lines = lines[:hdr_idx + 1]
    elif mod == 'hdronly': lines = [l for l in lines if l.startswith('#')]
    elif mod == 'extracol': lines = [l + ',1' if not l.startswith('#') else l for l in lines]
    elif mod == 'misscol': lines = [','.join(l.split(',')[:-1]) if not l.startswith('#') else l for l in lines]
    elif mod == 'dup': lines.append(lines[row])
    elif mod == 'self': c = lines[row].split(','); c[1] = c[0]; lines[row] = ','.join(c)
    elif mod == 'bigid': c = lines[row].split(','); c[1] = '100000'; lines[row] = ','.join(c)
    f = W + '/s.contacts.csv'; open(f, 'w').write('\n'.join(lines) + '\n')
    out = W + '/out'; shutil.rmtree(out, ignore_errors=True)
    rc, err = run([C, 'fabric', f, '--out', out], timeout=60)
    st[rc] = st.get(rc, 0) + 1
    bad = None
    if rc not in (0, 2): bad = f'rc {rc}'
    elif rc == 2 and "field '" not in err: bad = 'refusal names no field'
    elif rc == 2 and os.path.exists(out) and os.listdir(out): bad = 'refusal wrote into OUT'
    elif rc == 0:
        for g in glob.glob(out + '/**/*', recursive=True):
            if os.path.isfile(g) and NON_FINITE.search(open(g, errors='replace').read()): bad = 'NaN/inf in ' + g; break
    if bad or rc == 0:
        print(('DEFECT ' if bad else 'ACCEPTED ') + f'{name} rc {rc} {bad or ""} | {err.splitlines()[-1][:200] if err else ""}')
print(st)
