#!/usr/bin/env python3
"""Which snapshot of a shear run the analysis takes as 'peak' for Figs. 6-9 (pipeline.cpp: the snapshot of the
manifest list with the largest header sigma_1/sigma_3, i.e. the instantaneous wall stresses), against the
largest Love-Weber ratio (sigma_1_contact/sigma_3_contact) and the 'peak' snapshot itself:
    python3 docs/dem_studies/set_s10/peak_pick.py calibration/data/dem/shear_p50_5651_s6 calibration/data/dem/shear_p50_5651_s10"""
import glob, os, sys

for d in sys.argv[1:]:
    out = []
    for s in sorted(glob.glob(os.path.join(d, '*_shear_*.contacts.csv'))):
        if s.endswith(('_shear_start.contacts.csv', '_shear_end.contacts.csv')):
            continue  # the analysis's list: start first (the reference, not a candidate), no end
        m = {}
        for line in open(s):
            if not line.startswith('#'):
                break
            if ':' in line:
                k, v = line[2:].split(':', 1)
                m[k.strip()] = v.strip()
        out.append((float(m['eps_1']), float(m['sigma_1']) / float(m['sigma_3']),
                    float(m['sigma_1_contact']) / float(m['sigma_3_contact']), os.path.basename(s)))
    w, c = max(out, key=lambda o: o[1]), max(out, key=lambda o: o[2])
    print(f"{os.path.basename(d)}: wall ratios {min(o[1] for o in out):.2f}-{max(o[1] for o in out):.2f}, "
          f"Love-Weber {min(o[2] for o in out):.2f}-{max(o[2] for o in out):.2f}")
    print(f"  picked (largest wall ratio): {w[3]} eps1 {w[0]:.4f} wall {w[1]:.3f} LW {w[2]:.3f}")
    print(f"  largest Love-Weber ratio:    {c[3]} eps1 {c[0]:.4f} wall {c[1]:.3f} LW {c[2]:.3f}")
