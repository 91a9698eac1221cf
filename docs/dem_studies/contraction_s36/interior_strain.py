#!/usr/bin/env python3
"""Where a specimen contracts at the start of constant-p shearing: its interior or its wall layer (session 36).

    python3 docs/dem_studies/contraction_s36/interior_strain.py OUT.csv RUN_DIR [RUN_DIR ...]

For every shear run directory (snapshots <name>_shear_start.particles.csv and <name>_shear_eps1_<x>.particles.csv,
which microplast-dem writes at the stage's snapshot_strains), the specimen is split into
  the interior: a window that leaves out 3 mean diameters (17 mm) along every wall at the start of shearing and
                then moves with the walls (its edges stay at the same fractions of the box), and
  the wall layer: the rest of the box.
Each region's solid area is the area of the disks clipped to it (a disk across the window's edge counts with its
part inside, so a disk that moves by less than its size does not jump in or out), its void ratio
e = (region area - solid)/solid, and its volumetric strain from the start of shearing
  eps_v = (e0 - e)/(1 + e0)   (compression positive; the area change of a region of constant solid area,
                               1 - A/A0, which is what the box's own e gives; the time series' eps_v is the
                               engineering sum eps_1 + eps_3, smaller by about eps_1 |eps_3| at large strain).
Columns: run, disks, p, e_box_start, e_interior_start, e_wall_start, interior_solid_fraction, eps_1 (the
snapshot's), eps_v_box, eps_v_interior, eps_v_wall (each 1 - A/A0), eps_v_box_sum (eps_1 + eps_3 of the snapshot,
the time series' definition, which the hardening fit reads), eps_v_interior_sum and eps_v_wall_sum (each region
in that convention: eps_v_box_sum plus the region's 1 - A/A0 in excess of the box's); and the interior window cut
into cells of about 8 mean diameters (~100 disks) that move with it: cells (nx x ny), cells_dilating (the fraction
whose eps_v < 0), cell_eps_v_sd / _min / _max (a shear band shows as cells that dilate while the rest contracts).
The last lines printed give each run's largest contraction of each region; OUT_summary.csv holds them, one row
per run.
Tests the reading that small specimens contract more at the start of shearing because of their wall layer
(docs/dem.md, "RVE study": 0.41-0.71 % at 1500 disks against 0.16 % at 5651)."""
import glob, math, os, re, sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from study_csv import read_with_comments as read, write_table  # noqa: E402

BAND = 3 * 0.00568  # 3 mean diameters of the paper's mixture (5 and 9 mm disks, 3:2 by area), m
CELL = 8 * 0.00568  # the cells of the interior's grid, about 8 mean diameters (~100 disks) at the start
# 48-point Gauss-Legendre nodes and weights on [-1, 1] (the clipped chord integral below)
_GL = None


def gauss_legendre(n=48):
    global _GL
    if _GL is None:
        xs, ws = [], []
        for i in range(1, n + 1):
            x = math.cos(math.pi * (i - 0.25) / (n + 0.5))
            for _ in range(100):
                p0, p1 = 1.0, x
                for k in range(2, n + 1):
                    p0, p1 = p1, ((2 * k - 1) * x * p1 - (k - 1) * p0) / k
                dp = n * (x * p1 - p0) / (x * x - 1)
                dx = p1 / dp
                x -= dx
                if abs(dx) < 1e-15:
                    break
            xs.append(x)
            ws.append(2 / ((1 - x * x) * dp * dp))
        _GL = list(zip(xs, ws))
    return _GL


def clipped_area(cx, cy, r, xlo, xhi, ylo, yhi):
    """Area of the disk (cx, cy, r) inside the rectangle [xlo, xhi] x [ylo, yhi]."""
    if cx - r >= xlo and cx + r <= xhi and cy - r >= ylo and cy + r <= yhi:
        return math.pi * r * r
    a, b = max(cx - r, xlo), min(cx + r, xhi)
    if a >= b or cy - r >= yhi or cy + r <= ylo:
        return 0.0
    # substitute x = cx + r sin(t) so the chord's square-root ends are smooth for the quadrature
    ta, tb = math.asin(max(-1.0, (a - cx) / r)), math.asin(min(1.0, (b - cx) / r))
    s = 0.0
    for xi, w in gauss_legendre():
        t = 0.5 * (ta + tb) + 0.5 * (tb - ta) * xi
        h = r * math.cos(t)
        chord = min(cy + h, yhi) - max(cy - h, ylo)
        if chord > 0:
            s += w * chord * r * math.cos(t)
    return 0.5 * (tb - ta) * s


def label(d):
    """The run's folder as given, without a trailing '/' (run folders of two campaigns share names)."""
    return os.path.normpath(d)


def snapshot(path):
    head, rows = read(path)
    return head, list(map(float, head['box'].split())), [(float(q['x']), float(q['y']), float(q['r'])) for q in rows]


out_csv, runs = sys.argv[1], sys.argv[2:]
rows = []
for d in runs:
    start_files = glob.glob(os.path.join(d, '*_shear_start.particles.csv'))
    if not start_files:
        sys.exit(f'{d}: no *_shear_start.particles.csv')
    head0 = read(start_files[0])[0]
    snaps = [(0.0, start_files[0])]
    for f in glob.glob(os.path.join(d, '*_shear_eps1_*.particles.csv')):
        m = re.search(r'_shear_eps1_([0-9.]+)\.particles\.csv$', f)  # the strain snapshots (not the q/p ones)
        if m:
            snaps.append((float(m.group(1)), f))
    ref = None
    ref_cells = None
    for _, f in sorted(snaps):
        head, (xlo, xhi, ylo, yhi), disks = snapshot(f)
        W, H = xhi - xlo, yhi - ylo
        if ref is None:  # the window's edges as fractions of the box at the start
            ref = (BAND / W, BAND / H)
        fx, fy = ref
        wx0, wx1, wy0, wy1 = xlo + fx * W, xhi - fx * W, ylo + fy * H, yhi - fy * H
        solid_box = sum(math.pi * r * r for (_, _, r) in disks)
        solid_in = sum(clipped_area(x, y, r, wx0, wx1, wy0, wy1) for (x, y, r) in disks)
        A_box, A_in = W * H, (wx1 - wx0) * (wy1 - wy0)
        e = dict(box=(A_box - solid_box) / solid_box, interior=(A_in - solid_in) / solid_in,
                 wall=((A_box - A_in) - (solid_box - solid_in)) / (solid_box - solid_in))
        if not rows or rows[-1]['_run'] != d:
            e_start = e
        row = {'_run': d, 'run': label(d), 'disks': len(disks), 'seed': head0.get('seed', ''),
               'p_kPa': '%.0f' % (0.5 * (float(head0['sigma_1']) + float(head0['sigma_3'])) / 1e3),
               'e_box_start': '%.5f' % e_start['box'], 'e_interior_start': '%.5f' % e_start['interior'],
               'e_wall_start': '%.5f' % e_start['wall'], 'interior_solid_fraction': '%.4f' % (solid_in / solid_box),
               'eps_1': '%.4f' % float(head.get('eps_1', 0))}
        for k in ('box', 'interior', 'wall'):
            row['eps_v_' + k] = '%.6f' % ((e_start[k] - e[k]) / (1 + e_start[k]))
        # the interior window cut into nx x ny cells of about CELL mean diameters at the start, moving with it:
        # how uniform its contraction is (a shear band shows as cells that dilate while the rest contracts)
        if ref_cells is None or rows[-1]['_run'] != d:
            ref_cells = (max(1, round((wx1 - wx0) / CELL)), max(1, round((wy1 - wy0) / CELL)))
            cell_e0 = None
        nx, ny = ref_cells
        cw, ch = (wx1 - wx0) / nx, (wy1 - wy0) / ny
        solid = [[0.0] * ny for _ in range(nx)]
        for (x, y, r) in disks:
            i0, i1 = int((x - r - wx0) // cw), int((x + r - wx0) // cw)
            j0, j1 = int((y - r - wy0) // ch), int((y + r - wy0) // ch)
            for i in range(max(0, i0), min(nx - 1, i1) + 1):
                for j in range(max(0, j0), min(ny - 1, j1) + 1):
                    solid[i][j] += clipped_area(x, y, r, wx0 + i * cw, wx0 + (i + 1) * cw, wy0 + j * ch, wy0 + (j + 1) * ch)
        ce = [(cw * ch - solid[i][j]) / solid[i][j] for i in range(nx) for j in range(ny)]
        if cell_e0 is None:
            cell_e0 = ce
        cev = [(a0 - a1) / (1 + a0) for a0, a1 in zip(cell_e0, ce)]
        mean = sum(cev) / len(cev)
        row['cells'] = '%dx%d' % (nx, ny)
        row['cells_dilating'] = '%.3f' % (sum(1 for v in cev if v < 0) / len(cev))
        row['cell_eps_v_sd'] = '%.6f' % math.sqrt(sum((v - mean) ** 2 for v in cev) / len(cev))
        row['cell_eps_v_min'] = '%.6f' % min(cev)
        row['cell_eps_v_max'] = '%.6f' % max(cev)
        row['eps_v_box_sum'] = '%.6f' % (float(head.get('eps_1', 0)) + float(head.get('eps_3', 0)))
        # each region in the time series' convention: the box's eps_1 + eps_3 plus the region's area strain in
        # excess of the box's (1 - A/A0 exceeds eps_1 + eps_3 by about -eps_1 eps_3, 0.6 % at eps_1 = 8 %, the same
        # for every region, since the regions move with the box)
        for k in ('interior', 'wall'):
            row['eps_v_%s_sum' % k] = '%.6f' % (float(row['eps_v_box_sum']) + float(row['eps_v_' + k]) - float(row['eps_v_box']))
        rows.append(row)
out = [{k: v for k, v in r.items() if k != '_run'} for r in rows]
write_table(out_csv, 'python3 docs/dem_studies/contraction_s36/interior_strain.py ' + ' '.join([out_csv] + runs), out)
summary = []
for run in dict.fromkeys(r['run'] for r in out):
    rr = [r for r in out if r['run'] == run]
    best = {k: max(rr, key=lambda r: float(r['eps_v_' + k])) for k in ('box_sum', 'interior_sum', 'wall_sum')}
    print(f"{run}: {rr[0]['disks']} disks, p {rr[0]['p_kPa']} kPa, e box / interior / wall {rr[0]['e_box_start']} / "
          f"{rr[0]['e_interior_start']} / {rr[0]['e_wall_start']} | largest contraction (eps_1 + eps_3) [%]: "
          + ', '.join(f"{k[:-4]} {100 * float(best[k]['eps_v_' + k]):.3f} at {best[k]['eps_1']}" for k in best))
    summary.append({'run': run, 'disks': rr[0]['disks'], 'seed': rr[0]['seed'], 'p_kPa': rr[0]['p_kPa'],
                    'e_box_start': rr[0]['e_box_start'], 'e_interior_start': rr[0]['e_interior_start'],
                    'e_wall_start': rr[0]['e_wall_start'],
                    **{f'max_eps_v_{k[:-4]}_pct': '%.3f' % (100 * float(best[k]['eps_v_' + k])) for k in best},
                    **{f'eps_1_at_max_{k[:-4]}': best[k]['eps_1'] for k in best}})
summary_csv = os.path.splitext(out_csv)[0] + '_summary.csv'
write_table(summary_csv, 'python3 docs/dem_studies/contraction_s36/interior_strain.py ' + ' '.join([out_csv] + runs)
            + '  (one row per run: the largest contraction of each region, eps_1 + eps_3 convention)', summary)
