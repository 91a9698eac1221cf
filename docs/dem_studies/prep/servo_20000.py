#!/usr/bin/env python3
"""Preparation (compaction of the generated gas to p = 5 kPa at I <= 1e-2, phi_mu = 16 deg) at
500, 1500, 5651 and 20000 disks: mean stress and void ratio against the step. Writes
docs/dem_studies/prep_servo.csv/.png/.gp.
    python3 docs/dem_studies/prep/servo_20000.py [RUN_ROOT]   (RUN_ROOT of run_campaign.sh, optional)"""
import csv, os, subprocess, sys
here = os.path.dirname(os.path.abspath(__file__)); out = os.path.dirname(here); root = os.path.dirname(os.path.dirname(out))
src = {"5651": os.path.join(root, "calibration/data/dem/isotropic_5651/isotropic.timeseries.csv"),
       "20000": os.path.join(out, "runs/rve_shear_p50_20000_prep.csv"),
       "1500": os.path.join(out, "runs/rve_shear_p50_1500.timeseries.csv"),
       "500": os.path.join(out, "runs/rve_shear_p50_500.timeseries.csv")}
rows_out = []
for n, f in src.items():
    if not os.path.exists(f):
        continue
    for r in csv.DictReader(l for l in open(f) if not l.startswith("#")):
        if "stage" in r and float(r["stage"]) != 0:
            continue
        rows_out.append((int(n), int(float(r["step"])), float(r["p"]) / 1e3, float(r["e"]), float(r["coordination"])))
with open(os.path.join(out, "prep_servo.csv"), "w") as f:
    f.write("# preparation stage (preset shear_p50 / isotropic): p [kPa], e, Z against the step; docs/dem_studies/prep/servo_20000.py\n")
    f.write("disks,step,p_kPa,e,coordination\n")
    for t in rows_out:
        f.write("%d,%d,%.6g,%.6g,%.4g\n" % t)
gp = os.path.join(out, "prep_servo.gp")
open(gp, "w").write(f"""set terminal pngcairo size 1400,600 font ',11'
set output '{out}/prep_servo.png'
set datafile separator ','
set multiplot layout 1,2 title 'Preparation to 5 kPa (compaction at a size-independent strain rate): overshoot at jamming grows with the box'
set xlabel 'step'
set ylabel 'p [kPa]'
set logscale y
set yrange [0.1:3000]
set grid
set key top left
plot for [n in '500 1500 5651 20000'] '{out}/prep_servo.csv' u ($1==n+0 ? $2 : 1/0):($3>0?$3:0.1) w l lw 1.5 t n.' disks', 5 dt 2 lc rgb 'black' t 'target 5 kPa'
unset logscale y
set yrange [0.2:0.3]
set ylabel 'void ratio e'
set key top right
plot for [n in '500 1500 5651 20000'] '{out}/prep_servo.csv' u ($1==n+0 ? $2 : 1/0):4 w l lw 1.5 t n.' disks', 0.2685 dt 2 lc rgb 'red' t 'paper e0'
unset multiplot
""")
subprocess.run(["gnuplot", gp], check=False)
for n in sorted({t[0] for t in rows_out}):
    rr = [t for t in rows_out if t[0] == n and t[1] > 200000]
    print(n, "rows", len(rr), "max p %.0f kPa" % max(t[2] for t in rr), "last step", rr[-1][1], "e %.4f" % rr[-1][3])
