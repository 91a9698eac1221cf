#!/usr/bin/env python3
"""Cost and outcome of the material-point presets as the initial mean stress p0 falls towards the
models' floor of p (p_min = 1 Pa in the shipped files): docs/accuracy.md, "Low mean stress".

    python3 docs/accuracy/low_stress.py [--driver build/dem/material/driver/microplast-point]
                                        [--timeout 150] [--out docs/accuracy]

Runs `microplast-point preset <path> -f <file> [-m <model>] --p0 <p0> --integrator <integrator>`
for every combination below, one at a time (CPU time of the child, from getrusage), and writes
low_stress.csv (one row per run) and, with gnuplot, low_stress.png (low_stress.gp) into --out.
A run that exceeds --timeout seconds of wall time is killed and recorded with status "timeout".
"""
import argparse, csv, os, resource, subprocess, sys, tempfile, time

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.normpath(os.path.join(here, '..', '..'))

# (label, file, model argument or None)
MATERIALS = [
    ('dem_micro', 'calibration/data/default_calibration.json', 'microstructural'),
    ('dem_mcc', 'calibration/data/default_calibration.json', 'modified_cam_clay'),
    ('paper_micro', 'material/data/paper_calibration.json', 'microstructural'),
    ('mcc_example', 'material/data/mcc_example.json', None),
]
PATHS = ['constant_p', 'drained_triaxial']
INTEGRATORS = ['implicit', 'explicit']
P0 = [3, 10, 30, 100, 300, 1e3, 1e4, 5e4, 1e6]


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith('#')))


def run_one(driver, material, path, integrator, p0, timeout, work):
    label, file, model = material
    out = os.path.join(work, f'{label}_{path}_{integrator}_{p0:g}.csv')
    cmd = [driver, 'preset', path, '-f', os.path.join(root, file), '--p0', repr(float(p0)),
           '--integrator', integrator, '--no-png', '--quiet', '-o', out]
    if model:
        cmd += ['-m', model]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        log, _ = proc.communicate(timeout=timeout)
        status = 'completed' if proc.returncode == 0 else f'exit_{proc.returncode}'
    except subprocess.TimeoutExpired:
        proc.kill()
        log, _ = proc.communicate()
        status = 'timeout'
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    increments, substeps, ratio = 0, 0, float('nan')
    if os.path.exists(out) and status != 'timeout':
        rows = read_rows(out)
        increments = len(rows) - 1
        substeps = sum(int(float(r['iterations'])) for r in rows)
        ratio = float(rows[-1]['stress_ratio']) if rows else float('nan')
    lines = log.strip().splitlines()
    errors = [l for l in lines if l.startswith('error:')]
    message = '' if status == 'completed' else (errors or lines or [''])[-1][:200].replace(',', ';')
    return {'material': label, 'file': file, 'model': model or 'modified_cam_clay', 'path': path,
            'integrator': integrator, 'p0': p0, 'status': status, 'cpu_s': round(cpu, 5),
            'wall_s': round(wall, 3), 'increments': increments, 'substeps_or_iterations': substeps,
            'final_stress_ratio': ratio, 'message': message}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--driver', default=os.path.join(root, 'build/dem/material/driver/microplast-point'))
    ap.add_argument('--timeout', type=float, default=150.0)
    ap.add_argument('--out', default=here)
    a = ap.parse_args()
    if not os.access(a.driver, os.X_OK):
        sys.exit(f'{a.driver}: not an executable (build the project first, docs/build.md)')
    fields = ['material', 'file', 'model', 'path', 'integrator', 'p0', 'status', 'cpu_s', 'wall_s',
              'increments', 'substeps_or_iterations', 'final_stress_ratio', 'message']
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for material in MATERIALS:
            for path in PATHS:
                for integrator in INTEGRATORS:
                    for p0 in P0:
                        r = run_one(a.driver, material, path, integrator, p0, a.timeout, work)
                        print(f"{r['material']:12s} {path:17s} {integrator:8s} p0={p0:<8g} {r['status']:10s} "
                              f"cpu {r['cpu_s']:8.2f} s  {r['substeps_or_iterations']:>9d}  {r['message']}",
                              flush=True)
                        rows.append(r)
    os.makedirs(a.out, exist_ok=True)
    tmp = os.path.join(a.out, '.low_stress.csv.tmp')
    with open(tmp, 'w', newline='') as f:
        f.write(f'# source: docs/accuracy/low_stress.py, driver {os.path.relpath(a.driver, root)}, '
                f'timeout {a.timeout:g} s of wall time; 300 increments per path (the presets\' default)\n')
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, os.path.join(a.out, 'low_stress.csv'))
    gp = os.path.join(here, 'low_stress.gp')
    subprocess.run(['gnuplot', '-e', f"dir='{a.out}'", gp], check=True)


if __name__ == '__main__':
    main()
