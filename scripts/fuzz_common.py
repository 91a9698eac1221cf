"""Helpers of session 38's input fuzzes (docs/*_studies/*_s38/*_fuzz.py): run a program and classify its exit,
set a member of a JSON document by path, the 60-disk base run of the `demo` preset, and the NaN / inf test of
written files. A fuzz imports it with sys.path.insert(0, <source>/scripts)."""
import json, os, re, subprocess

# a NaN or inf as a CSV cell, a JSON value or a `# key: value` comment
NON_FINITE = re.compile(r'(^|[,\s:\[])-?(nan|inf)([,\s\]]|$)', re.I | re.M)


def run(cmd, timeout=60):
    """(exit code or 'timeout', stdout + stderr stripped) of cmd."""
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return r.returncode, (r.stdout + r.stderr).strip()
    except subprocess.TimeoutExpired:
        return 'timeout', ''


def set_path(o, p, v):
    """Sets member p (a tuple of keys and indices) of o to v, or deletes it for v == "DELETE"; False when p does
    not lead to a member (an index past the end, a leaf in the way)."""
    for k in p[:-1]:
        if isinstance(o, dict) and k not in o: o[k] = {}
        if isinstance(o, list) and (not isinstance(k, int) or k >= len(o)): return False
        o = o[k]
    if not isinstance(o, (dict, list)): return False
    if v == "DELETE":
        if isinstance(o, dict) and p[-1] in o: del o[p[-1]]
        elif isinstance(o, list) and isinstance(p[-1], int) and p[-1] < len(o): del o[p[-1]]
        else: return False
    else:
        if isinstance(o, list) and p[-1] >= len(o): return False
        o[p[-1]] = v
    return True


def leaves(o, p=()):
    """The paths of every leaf of a JSON document."""
    if isinstance(o, dict):
        for k, v in o.items(): yield from leaves(v, p + (k,))
    elif isinstance(o, list):
        for i, v in enumerate(o): yield from leaves(v, p + (i,))
    else: yield p


def demo_base(dem_exe, work):
    """Runs the `demo` preset's preparation and 5 kPa hold at 60 disks into WORK/base; returns (its scenario,
    the folder)."""
    demo = json.loads(subprocess.run([dem_exe, '--print-preset', 'demo'], capture_output=True, text=True, check=True).stdout)
    demo['stages'] = demo['stages'][:2]; demo['specimen']['n_particles'] = 60
    demo['output']['directory'] = os.path.join(work, 'base')
    json.dump(demo, open(os.path.join(work, 'base.json'), 'w'))
    subprocess.run([dem_exe, '--scenario', os.path.join(work, 'base.json'), '--no-vtu', '--no-figures', '--no-progress'],
                   check=True, capture_output=True)
    return demo, os.path.join(work, 'base')
