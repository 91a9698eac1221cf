#!/usr/bin/env python3
# Session 38: microplast-dem and microplast-dem-bench options set to -1, 0, 1e300, 'abc', '', 1e9, 2.5, nan and
# 99999999999999999999, and presets by name; prints each exit and last message (~10 s). Run from the source tree
# after building build/dem; the paths below are that layout.
import subprocess, os, shutil
import sys
B = sys.argv[1] if len(sys.argv) > 1 else 'build/dem'
W = '/tmp/cli_fuzz'; shutil.rmtree(W, ignore_errors=True); os.makedirs(W)
dem = B + '/calibration/dem/microplast-dem'
bench = B + '/calibration/dem/microplast-dem-bench'
pk = '/work/shared/bench/packing_5651.txt'
vals = ['-1', '0', '1e300', 'abc', '', '1e9', '2.5', 'nan', '99999999999999999999']
cases = []
for opt in ['--n-particles', '--seed', '--threads', '--stop-after-steps']:
    for v in vals:
        cases.append((f'dem {opt} {v!r}', [dem, '--preset', 'demo', opt, v, '--output', W + '/d', '--no-vtu', '--no-figures', '--no-progress', '--stop-after-steps' if opt != '--stop-after-steps' else '--seed', '1']))
for v in vals:
    cases.append((f'bench steps {v!r}', [bench, pk, v, '--warmup', '1']))
    cases.append((f'bench --warmup {v!r}', [bench, pk, '2', '--warmup', v]))
    cases.append((f'bench --threads {v!r}', [bench, pk, '2', '--warmup', '1', '--threads', v]))
for v in ['walls', 'xyz', '']:
    cases.append((f'dem --boundary {v!r}', [dem, '--preset', 'demo', '--boundary', v, '--output', W + '/d', '--no-vtu', '--no-figures', '--no-progress', '--stop-after-steps', '1']))
for v in ['nosuch', 'demo_dense', 'shear_p0', 'shear_p-5', 'shear_p1e9', 'shear_pabc', 'shear_p50', 'shear_p1000000']:
    cases.append((f'dem --preset {v!r}', [dem, '--preset', v, '--output', W + '/d', '--no-vtu', '--no-figures', '--no-progress', '--stop-after-steps', '1']))
for name, cmd in cases:
    shutil.rmtree(W + '/d', ignore_errors=True)
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
        rc, err = r.returncode, (r.stdout + r.stderr).strip()
    except subprocess.TimeoutExpired:
        rc, err = 'timeout', ''
    last = [l for l in err.splitlines() if l.strip()]
    print(f'{name}: rc {rc} | {last[-1][:200] if last else ""}')
