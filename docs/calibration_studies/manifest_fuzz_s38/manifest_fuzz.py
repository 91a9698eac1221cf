#!/usr/bin/env python3
"""Session 38: every member of the synthetic campaign's manifest mutated in turn, `microplast-calibrate run` on each.

usage: manifest_fuzz.py BUILD_DIR [WORK_DIR]     (e.g. build/dem /tmp/manifest_fuzz; ~80 s, 1386 runs)

Writes the synthetic campaign (`microplast-calibrate synthetic --disks 2000`), then sets each member (and the
optional keys) to each value of `vals` or leaves it out, and runs `run --manifest M --out OUT --no-figures`.
Prints a DEFECT line for an exit other than 0 or 2, a refusal whose message names no file or no field or that
left OUT, and an accepted run that wrote NaN / inf or a null parameter; ACCEPTED lines list what passed.
"""
import json, subprocess, os, copy, shutil, re, sys, glob
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'scripts'))
from fuzz_common import NON_FINITE, demo_base, leaves, run, set_path  # noqa: E402
build = sys.argv[1]
work = sys.argv[2] if len(sys.argv) > 2 else '/tmp/manifest_fuzz'
C = os.path.join(build, 'calibration/analysis/microplast-calibrate')
base_dir = os.path.join(work, 'syn')
shutil.rmtree(base_dir, ignore_errors=True)
subprocess.run([C, 'synthetic', '--out', base_dir, '--disks', '2000'], check=True, capture_output=True)
src = json.load(open(base_dir + '/manifest.json'))
W = os.path.join(work, 'mf'); shutil.rmtree(W, ignore_errors=True); os.makedirs(W)
for f in os.listdir(base_dir):
    if f != 'manifest.json': os.symlink(os.path.join(base_dir, f), os.path.join(W, f))
targets = [p for p in leaves(src) if p[0] != 'truth']
# containers too, and optional keys
targets += [('isotropic',), ('shear',), ('cycles',), ('shear', 0), ('isotropic', 0), ('shear', 0, 'snapshots')]
opt = ['eq7_adopted_starts', 'eq7_x_max', 'eq8_normalisation', 'eq8_early_q_over_p', 'eq8_stress', 'network',
       'network_boundary_layer', 'k_n', 'k_t', 'iso_p_min', 'notes', 'description', 'comment', 'regenerate_args',
       ('isotropic', 0, 'stages'), ('isotropic', 0, 'p_starts'), ('isotropic', 0, 'reduce'), ('isotropic', 0, 'seed'),
       ('shear', 0, 'stages'), ('shear', 0, 'seed'), ('shear', 0, 'reduce')]
targets += [o if isinstance(o, tuple) else (o,) for o in opt]
vals = [-1, 0, 1e300, 1e-300, -1e-300, "abc", None, True, [], {}, 2.5, 1e9, "DELETE", 0.5, "all", ["abc"], [0], [-1], [1e300], "iso_cycles.csv", "stage_end"]
n = 0; stats = {}
for p in targets:
    for v in vals:
        m = copy.deepcopy(src)
        if not set_path(m, p, v): continue
        mf = W + '/manifest.json'; json.dump(m, open(mf, 'w'))
        out = W + '/out'; shutil.rmtree(out, ignore_errors=True)
        rc, err = run([C, 'run', '--manifest', mf, '--out', out, '--no-figures', '--quiet'], timeout=60)
        n += 1
        name = '.'.join(map(str, p)) + ' = ' + json.dumps(v)
        bad = None
        if rc == 0:
            for f in glob.glob(out + '/**/*', recursive=True):
                if os.path.isfile(f):
                    t = open(f, errors='replace').read()
                    if NON_FINITE.search(t): bad = 'NaN/inf in ' + f; break
            cal = json.load(open(out + '/calibration.json'))
            for sec in ('microstructural', 'modified_cam_clay', 'reference_state'):
                for k, e in cal[sec].items():
                    if isinstance(e, dict) and e.get('value') is None: bad = f'null {sec}.{k}'
        elif rc == 2:
            if not re.search(r"input error: \S+: field '", err): bad = 'refusal without a file and a field: ' + err[-200:]
            elif os.path.exists(out): bad = 'refusal left OUT'
        else:
            bad = f'rc {rc}: ' + err[-300:]
        stats[rc] = stats.get(rc, 0) + 1
        if bad: print("DEFECT", name, "|", bad)
        if rc == 0: print("ACCEPTED", name)
print(n, 'runs', stats)
