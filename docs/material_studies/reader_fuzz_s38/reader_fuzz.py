#!/usr/bin/env python3
"""Session 38: the two calibration-file readers and the driver on mutated copies of the default calibration.

usage: reader_fuzz.py BUILD_DIR [WORK_DIR]     (e.g. build/dem /tmp/reader_fuzz; ~40 s)

Each parameter value, option, reference_state member and schema key of calibration/data/default_calibration.json
is set in turn to each value of VALUES (a value's ci95 is dropped with it) or left out, and
  1. `microplast-calibrate validate F` is compared with `microplast-point preset isotropic -f F -m MODEL -n 2`
     for both models (accepted = exit 0 for validate, exit != 2 for the driver): every disagreement is printed;
  2. the `constant_p` and `cyclic` presets (-n 40) run on the same files for both models: any NaN / inf in a
     written CSV, a refusal (exit 2) that leaves a CSV or does not name the file and a field, and the exits 1
     ("stopped early") are printed.
"""
import copy, json, os, subprocess, sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'scripts'))
from fuzz_common import NON_FINITE, leaves, run  # noqa: E402

build = sys.argv[1]
work = sys.argv[2] if len(sys.argv) > 2 else '/tmp/reader_fuzz'
root = os.path.dirname(os.path.abspath(__file__)) + '/../../..'
point = os.path.join(build, 'material/driver/microplast-point')
calibrate = os.path.join(build, 'calibration/analysis/microplast-calibrate')
src = json.load(open(os.path.join(root, 'calibration/data/default_calibration.json')))
os.makedirs(work, exist_ok=True)
VALUES = [-1, 0, 1e300, 1e-300, -1e-300, "abc", None, True, [], 2.5, 1e9, "DELETE", 1, 0.5, -0.0, 1e-5, 10, 89, 90,
          0.49, 0.5001, "1", {"value": 1}, {"value": "abc"}, {"value": 2.5, "unit": "kPa"}, {"value": 2.5, "unit": "m"}]




targets = [p for p in leaves(src)
           if p[0] in ('microstructural', 'modified_cam_clay', 'reference_state', 'schema', 'schema_version') and
           (p[-1] == 'value' or p[0] in ('schema', 'schema_version') or p[-1] in ('flow_rule', 'invariants'))]


def mutated(p, v):
    j = copy.deepcopy(src)
    o = j
    for k in p[:-1]:
        o = o[k]
    if v == "DELETE":
        del o[p[-1]]
    else:
        o[p[-1]] = v
    if p[-1] == 'value':
        j[p[0]][p[1]].pop('ci95', None)
    return j




files = disagree = 0
runs = bad = stopped = 0
for p in targets:
    for v in VALUES:
        f = os.path.join(work, 'c.json')
        json.dump(mutated(p, v), open(f, 'w'))
        files += 1
        name = '.'.join(map(str, p)) + ' = ' + json.dumps(v)
        rc_v, out_v = run([calibrate, 'validate', f])
        drv = [run([point, 'preset', 'isotropic', '-f', f, '-m', m, '-n', '2', '--no-png', '-q', '-o',
                    os.path.join(work, 'i.csv')]) for m in ('microstructural', 'modified_cam_clay')]
        if (rc_v == 0) != all(rc != 2 for rc, _ in drv):
            disagree += 1
            print('readers disagree:', name, '| validate', rc_v, out_v.splitlines()[-1] if out_v else '',
                  '| driver', [(rc, o.splitlines()[-1] if o else '') for rc, o in drv])
        for preset in ('constant_p', 'cyclic'):
            for m in ('microstructural', 'modified_cam_clay'):
                csv = os.path.join(work, 'o.csv')
                if os.path.exists(csv):
                    os.remove(csv)
                rc, out = run([point, 'preset', preset, '-f', f, '-m', m, '-n', '40', '--no-png', '-q', '-o', csv])
                runs += 1
                text = open(csv).read().lower() if os.path.exists(csv) else ''
                if ('nan' in text or 'inf' in text or rc not in (0, 1, 2) or
                        (rc == 2 and (os.path.exists(csv) or f not in out or 'field' not in out))):
                    bad += 1
                    print('DEFECT:', name, preset, m, rc, out[-300:])
                elif rc == 1 and (p[0] == m or p[0] not in ('microstructural', 'modified_cam_clay')):
                    stopped += 1
                    print('stopped early:', name, preset, m, out.splitlines()[-1] if out else '')
print(f'{files} files: {disagree} on which the readers disagree; {runs} preset runs: {bad} defects '
      f'(NaN/inf, refusal leaving a CSV or not naming file and field), {stopped} stopped early (exit 1)')
