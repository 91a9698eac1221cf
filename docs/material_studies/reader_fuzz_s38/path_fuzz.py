#!/usr/bin/env python3
"""Session 38: every member of a path file (docs/driver.md's example, fewer increments) mutated in turn and run
with `microplast-point run -p PATH -f calibration/data/default_calibration.json -m MODEL` for both models.

usage: path_fuzz.py BUILD_DIR [WORK_DIR]   (~12 s, 1144 runs)
Prints DEFECT for an exit other than 0, 1, 2, NaN / inf in a CSV, or a refusal (exit 2) that wrote a CSV or
names no field; STOPPED for exit 1 (a path the model cannot follow); last line: the exit codes counted.
"""
import json, subprocess, os, copy, re, sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'scripts'))
from fuzz_common import NON_FINITE, demo_base, leaves, run, set_path  # noqa: E402
root = os.path.dirname(os.path.abspath(__file__)) + '/../../..'
B = os.path.join(sys.argv[1], 'material/driver/microplast-point')
F = os.path.join(root, 'calibration/data/default_calibration.json')
W = sys.argv[2] if len(sys.argv) > 2 else '/tmp/path_fuzz'; os.makedirs(W, exist_ok=True)
src = {"name": "constant p shearing after isotropic loading", "geometry": "biaxial",
       "steps": [{"increments": 20, "impose": {"sigma_1": 100e3, "sigma_2": 100e3, "sigma_3": 100e3}},
                 {"duration": 2, "increments": 30, "impose": [{"quantity": "eps_1", "change": 0.01},
                   {"quantity": "eps_2", "hold": True}, {"combination": {"sigma_1": 0.5, "sigma_3": 0.5}, "hold": True}]}]}
targets = list(leaves(src)) + [('steps',), ('steps', 0), ('steps', 1, 'impose'), ('steps', 0, 'impose'), ('steps', 1, 'impose', 2, 'combination'),
                               ('steps', 0, 'duration'), ('steps', 1, 'impose', 0, 'target'), ('extra',)]
vals = [-1, 0, 1e300, 1e-300, -1e-300, "abc", None, True, [], {}, 2.5, 1e9, "DELETE", 0.5, "hold", {"target": 1}, {"change": 1e300},
        {"hold": False}, 1e12, -1e9, 1e7, "sigma_1", "eps_1", {"sigma_1": 1}, [{"quantity": "eps_1"}]]
st = {}
for p in targets:
    for v in vals:
        j = copy.deepcopy(src)
        if not set_path(j, p, v): continue
        pf = W + '/path.json'; json.dump(j, open(pf, 'w'))
        for model in ('microstructural', 'modified_cam_clay'):
            out = W + '/o.csv'
            if os.path.exists(out): os.remove(out)
            rc, err = run([B, 'run', '-p', pf, '-f', F, '-m', model, '--no-png', '-q', '-o', out], timeout=60)
            st[rc] = st.get(rc, 0) + 1
            name = '.'.join(map(str, p)) + ' = ' + json.dumps(v) + ' ' + model
            t = open(out).read() if os.path.exists(out) else ''
            bad = None
            if rc not in (0, 1, 2): bad = f'rc {rc}'
            elif NON_FINITE.search(t): bad = 'NaN/inf in CSV'
            elif rc == 2 and (t or "field '" not in err): bad = 'refusal left a CSV or names no field'
            if bad: print('DEFECT', name, '|', bad, '|', err[-250:])
            elif rc == 1: print('STOPPED', name, '|', err.splitlines()[-1][:200] if err else '')
print(st)
