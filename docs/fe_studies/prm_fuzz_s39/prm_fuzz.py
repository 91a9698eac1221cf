#!/usr/bin/env python3
"""Session 39: every entry of microplast-fe-biaxial's parameter file set in turn to one of a list of values with
`--set 'Section/Entry=value'`, on the one-element scene (fe_demo/parameters.prm, Scene/Scene = element, 20 shear
steps, no PNG, no VTU), and run.

usage: prm_fuzz.py BUILD_DIR [WORK_DIR]   (~5 min)
Prints DEFECT for an exit other than 0, 1, 2, a timeout (60 s), NaN / inf in a written CSV, a refusal (exit 2)
that names neither the entry nor a field, or wrote a CSV, or a log with an MPI abort or a stack trace; STOPPED for exit 1 (the run did not complete: its last
line); last line: the exit codes counted. Session 39, after 394afa2 + the linear-solver change: 53 entries x 13
values, {2: 564, 0: 103, 1: 22} in 9 min 45 s, no DEFECT (before the linear-solver change, Geometry/Width = 1e9
ended in a deal.II stack trace, exit 1; the fuzz's first version wrote into the folder it was started from); with
the UMAT's initial-state check, {2: 576, 0: 103, 1: 10}, no DEFECT (docs/fe_demo.md).
Session 40: an entry whose refusal of 'abc' names a [Selection a|b|...] or [Bool] pattern is also run with each of
its allowed values (the generic values above never chose Newton/Linear solver = gmres-amg, which ended every run in
an MPI abort until 4290892).
"""
import glob, os, re, shutil, subprocess, sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..', 'scripts'))
from fuzz_common import NON_FINITE, run  # noqa: E402
root = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..'))
B = os.path.abspath(os.path.join(sys.argv[1], 'fe_demo/microplast-fe-biaxial'))
W = os.path.abspath(sys.argv[2] if len(sys.argv) > 2 else '/tmp/prm_fuzz'); os.makedirs(W, exist_ok=True)
os.chdir(W)  # (a relative or empty Scene/Output directory, a UMAT call log: written here, not where it is started)
text = subprocess.run([B, '--print-parameters'], capture_output=True, text=True, check=True).stdout
entries, section = [], []
for line in text.splitlines():
    m = re.match(r'\s*subsection (.*)', line)
    if m: section.append(m.group(1).strip()); continue
    if re.match(r'\s*end\s*$', line): section.pop(); continue
    m = re.match(r'\s*set (.*?)\s*=', line)
    if m: entries.append('/'.join(section + [m.group(1)]))
base = ['Scene/Scene=element', 'Loading/Shear steps=20', 'Output/PNG=false', 'Output/VTU every=0']
vals = ['nan', 'inf', '-1', '0', '1e300', '-1e300', 'abc', '', '1e-300', '0.5', '2', '1e9', os.path.join(W, 'no', 'such')]
st = {}
def allowed_values(err):  # the options a Selection / Bool pattern names in the refusal of 'abc'
    m = re.search(r'pattern <\[Selection (.*?) ?\]>', err)
    if m: return m.group(1).split('|')
    return ['true', 'false'] if 'pattern <[Bool]>' in err else []
for e in entries:
    todo, tried = list(vals), set()
    while todo:
        v = todo.pop(0)
        if v in tried: continue
        tried.add(v)
        out = os.path.join(W, 'out'); shutil.rmtree(out, ignore_errors=True)
        sets = base + [f'Scene/Output directory={out}', f'{e}={v}']
        cmd = [B, os.path.join(root, 'fe_demo/parameters.prm')]
        for s in sets: cmd += ['--set', s]
        rc, err = run(cmd, timeout=60)
        if v == 'abc' and rc == 2: todo += allowed_values(err)
        st[rc] = st.get(rc, 0) + 1
        csvs = glob.glob(os.path.join(out, '**', '*.csv'), recursive=True)
        for d in os.listdir(W):  # outputs the entry sent elsewhere in W (relative output folders, call logs)
            if d != 'out': shutil.rmtree(os.path.join(W, d), ignore_errors=True) if os.path.isdir(os.path.join(W, d)) else os.remove(os.path.join(W, d))
        bad = None
        if rc not in (0, 1, 2): bad = f'rc {rc}'
        elif any(NON_FINITE.search(open(f).read()) for f in csvs): bad = 'NaN/inf in a CSV'
        elif rc == 2 and ("field '" not in err or csvs): bad = 'refusal names no field or wrote a CSV'
        elif 'MPI_FINALIZE' in err or 'Stacktrace' in err: bad = 'an MPI abort or a stack trace'
        last = err.splitlines()[-1][:220] if err else ''
        if bad: print('DEFECT', f'{e}={v!r}', '|', bad, '|', last)
        elif rc == 1: print('STOPPED', f'{e}={v!r}', '|', last)
print(st)
