#!/usr/bin/env python3
"""Session 18: compare a run's output folder with a committed one (docs/dem_speed.md, "Session 18").

    python3 compare_with_committed.py COMMITTED_DIR RUN_DIR PREFIX

Time series PREFIX.timeseries.csv: per column shared by both, the values compared as doubles;
the five contact-stress columns apart (their largest difference relative to the row's p_contact).
Contact snapshots *.contacts.csv: every value equal, or equal at the committed file's printed
precision (files written before session 9 print 10 significant digits). Final packing: data lines.
"""
import csv, glob, os, sys

CONTACT = {"sigma_1_contact", "sigma_3_contact", "p_contact", "q_contact", "sigma_xy_contact"}


def table(path):
    rows = [l for l in open(path) if not l.startswith('#')]
    r = list(csv.reader(rows))
    return r[0], r[1:]


def main(committed, run, prefix):
    ha, a = table(os.path.join(committed, prefix + ".timeseries.csv"))
    hb, b = table(os.path.join(run, prefix + ".timeseries.csv"))
    common = [c for c in ha if c in hb]
    equal, differ, cdiff, cmax = 0, {}, 0, 0.0
    for ra, rb in zip(a, b):
        da, db = dict(zip(ha, ra)), dict(zip(hb, rb))
        for c in common:
            u, v = float(da[c]), float(db[c])
            if c in CONTACT:
                if u != v:
                    cdiff += 1
                    cmax = max(cmax, abs(u - v) / max(abs(float(da["p_contact"])), 1e-300))
            elif u == v:
                equal += 1
            else:
                differ[c] = differ.get(c, 0) + 1
    print(f"time series: rows {len(a)} / {len(b)}, {len(common)} common columns, {equal} values equal, "
          f"other columns differing: {differ or 'none'}; contact-stress values differing {cdiff}, "
          f"largest |difference| / |p_contact| {cmax:.2e}")
    files = rows = bad = 0
    for f in sorted(glob.glob(os.path.join(committed, "*.contacts.csv"))):
        g = os.path.join(run, os.path.basename(f))
        if not os.path.exists(g):
            print("missing in the run:", os.path.basename(f))
            bad += 1
            continue
        A = [l.strip().split(',') for l in open(f) if not l.startswith('#')][1:]
        B = [l.strip().split(',') for l in open(g) if not l.startswith('#')][1:]
        files += 1
        if len(A) != len(B):
            print("rows differ:", os.path.basename(f))
            bad += 1
            continue
        for ra, rb in zip(A, B):
            rows += 1
            for x, y in zip(ra, rb):
                u, v = float(x), float(y)
                if u != v and float('%.10g' % v) != u:
                    bad += 1
    print(f"snapshots: {files}, {rows} contact rows, values differing: {bad}")
    fa, fb = os.path.join(committed, prefix + ".final_packing.txt"), os.path.join(run, prefix + ".final_packing.txt")
    if os.path.exists(fa) and os.path.exists(fb):
        same = [l for l in open(fa) if not l.startswith('#')] == [l for l in open(fb) if not l.startswith('#')]
        print("final packing:", "identical" if same else "DIFFERS")
    return 0 if not differ and bad == 0 else 1


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    sys.exit(main(*sys.argv[1:]))
