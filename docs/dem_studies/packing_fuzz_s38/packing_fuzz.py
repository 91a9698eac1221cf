#!/usr/bin/env python3
"""Session 38: lines of a packing file mutated one at a time (a disk line, the '# box' and '# boundary' headers,
no / one / two disks, a duplicate), each run for one 2000-20000-step hold at 5 kPa between walls.

usage: packing_fuzz.py BUILD_DIR [WORK_DIR]   (~2 s after a 0.5 s base run)
The base packing is the `demo` preset's preparation and 5 kPa hold at 60 disks. Prints each case with its exit
and last message; DEFECT for an exit other than 0, 1, 2, a refusal that wrote its output folder or names no
field, or NaN / inf in a written CSV; last line: the exit codes counted.
"""
import json, subprocess, os, re, shutil, glob, sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'scripts'))
from fuzz_common import NON_FINITE, demo_base, leaves, run, set_path  # noqa: E402
D = os.path.join(sys.argv[1], 'calibration/dem/microplast-dem')
work = sys.argv[2] if len(sys.argv) > 2 else '/tmp/packing_fuzz'
W = os.path.join(work, 'pk'); shutil.rmtree(W, ignore_errors=True); os.makedirs(W)
demo, base_dir = demo_base(D, work)
base = open(os.path.join(base_dir, 'demo.final_packing.txt')).read().splitlines()
sc = demo
sc['stages'] = [sc['stages'][1]]; sc['stages'][0]['max_steps'] = 20000; sc['stages'][0]['min_steps'] = 2000
sc['stages'][0]['output_interval'] = 1000
hdr = {2: 'box', 3: 'boundary'}
disk = 6  # first disk line
line_vals = ["nan 0.03 0.0025", "inf 0.03 0.0025", "1e300 0.03 0.0025", "-1 0.03 0.0025", "0.03 0.03 0", "0.03 0.03 -0.001",
             "0.03 0.03 1e300", "0.03 0.03 nan", "", "abc", "0.029253070030734154,0.031901900961835719,0.0025", "0.03 0.03",
             "0.03 0.03 0.0025 7", "0.03 0.03 0.1", "0.0292530700307 0.0319019009618 0.0025", "0x1p-3 0.03 0.0025", "1e-300 1e-300 1e-300",
             "0.03 0.03 0.0025 # comment", "  0.03\t0.03\t0.0025", "0.03 0.03 0.0025e", "+0.03 +0.03 +0.0025", "0.03 0.03 2.5e-3x"]
box_vals = ["# box 0 0 0 0", "# box nan 1 0 1", "# box 1 0 0 1", "# box 0 1e300 0 1e300", "# box 0.0086 0.0641 0.0059", "# box a b c d",
            "# box 0.0086 0.0641 0.0059 0.0435 7", "# box -1e300 1e300 -1e300 1e300", "# box 0.02 0.05 0.01 0.04"]
bnd_vals = ["# boundary periodic", "# boundary xyz", "# boundary", "# boundary walls periodic"]
cases = []
for v in line_vals: cases.append(('disk line', v, {disk: v}))
for v in box_vals: cases.append(('box', v, {2: v}))
for v in bnd_vals: cases.append(('boundary', v, {3: v}))
cases.append(('no disks', '', 'nodisks')); cases.append(('one disk', '', 'one')); cases.append(('two disks', '', 'two'))
cases.append(('duplicate line', '', 'dup')); cases.append(('empty file', '', 'empty'))
st = {}
for what, v, mod in cases:
    lines = list(base)
    if isinstance(mod, dict):
        for k, t in mod.items(): lines[k] = t
    elif mod == 'nodisks': lines = lines[:6]
    elif mod == 'one': lines = lines[:7]
    elif mod == 'two': lines = lines[:8]
    elif mod == 'dup': lines.append(lines[6])
    elif mod == 'empty': lines = []
    pf = W + '/p.txt'; open(pf, 'w').write('\n'.join(lines) + ('\n' if lines else ''))
    s = json.loads(json.dumps(sc)); s['specimen']['packing'] = pf; s['output']['directory'] = W + '/out'
    shutil.rmtree(W + '/out', ignore_errors=True)
    sf = W + '/s.json'; json.dump(s, open(sf, 'w'))
    rc, err = run([D, '--scenario', sf, '--no-vtu', '--no-figures', '--no-progress'], timeout=60)
    st[rc] = st.get(rc, 0) + 1
    bad = None
    if rc not in (0, 1, 2): bad = f'rc {rc}'
    elif rc == 2 and os.path.exists(W + '/out'): bad = 'refusal wrote OUT'
    elif rc == 2 and "field '" not in err: bad = 'refusal names no field'
    elif rc == 0:
        for f in glob.glob(W + '/out/*.csv'):
            if NON_FINITE.search(open(f).read()): bad = 'NaN/inf in ' + f
    last = err.splitlines()[-1][:220] if err else ''
    print(('DEFECT ' if bad else '') + f'{what} [{v}] rc {rc} {bad or ""} | {last}')
print(st)
