#!/usr/bin/env python3
"""Z and the contact-normal anisotropy a_c = 2 |<exp(2 i alpha)>| of the q/p snapshots (and eps1 = 0.25 %) of shear runs:
    python3 fabric_qp.py RUN_DIR [RUN_DIR ...]"""
import csv, glob, math, sys, os
for d in sys.argv[1:]:
    for f in sorted(glob.glob(d + '/*shear_eps1_*_qp*.contacts.csv')) + sorted(glob.glob(d + '/*shear_eps1_0.0025.contacts.csv')):
        lines = open(f).read().splitlines()
        meta = {l[2:].split(':', 1)[0]: l.split(':', 1)[1].strip() for l in lines if l.startswith('# ') and ':' in l}
        rows = list(csv.DictReader(l for l in lines if not l.startswith('#')))
        n = len(rows)
        c = sum(math.cos(2 * math.radians(float(x['alpha_deg']))) for x in rows) / n
        s = sum(math.sin(2 * math.radians(float(x['alpha_deg']))) for x in rows) / n
        N = int(meta.get('n_particles', 0))
        s1, s3 = float(meta['sigma_1']), float(meta['sigma_3'])
        print('%-8s %-42s e1 %.5f Z %.3f a_c %.4f theta %.0f s1 %.1f s3 %.1f q/p %.3f' % (os.path.basename(d), os.path.basename(f)[:-13], float(meta['eps_1']), 2 * n / N, 2 * math.hypot(c, s), 0.5 * math.degrees(math.atan2(s, c)) % 180, s1/1e3, s3/1e3, 2*(s1-s3)/(s1+s3)))
