#!/usr/bin/env python3
"""The p = 50 kPa, 5651-disk shear preset at an axial inertial number of 1e-3 and 7e-4, seeds 1-5
(seed 1: the committed sets shear_p50_5651_s10 / _s15; seeds 2-5: the time series here, from lane.sh).
One row per run: summarize.py's 0.5 % window numbers, the mean and largest row inertial number of the
shear stage, and q/p at the end (row mean over eps_1 >= 9 %, walls: the MCC M input). Run from the
repository root:
    python3 docs/dem_studies/set_s15/rate_seeds/table.py > docs/dem_studies/set_s15/rate_seeds_p50.csv"""
import os, subprocess, sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "../../../.."))
sys.path.insert(0, os.path.join(ROOT, "docs/dem_studies"))
from study_csv import last_stage, rows_of  # noqa: E402


def stats(f):
    st = last_stage(rows_of(f))
    v = [float(r["inertial_number"]) for r in st]
    end = [r for r in st if float(r["eps_1"]) >= 0.09]
    return max(v), sum(v) / len(v), sum(float(r["q"]) / float(r["p"]) for r in end) / len(end)


print("seed,I_axial,e_start,peak_wall,peak_lw,residual_wall,residual_lw,eps_v_max_pct,eps1_at_eps_v_max,eps_v_end_pct,p_sd_kPa,I_mean,I_max,qp_end")
for s in range(1, 6):
    for tag, lab in (("i10", "1e-3"), ("i7", "7e-4")):
        if s == 1:
            f = os.path.join(ROOT, "calibration/data/dem", "shear_p50_5651_" + ("s10" if tag == "i10" else "s15"), "shear_p50.timeseries.csv")
        else:
            f = os.path.join(HERE, f"shear_p50_seed{s}_{tag}.timeseries.csv")
        out = subprocess.run(["python3", os.path.join(ROOT, "docs/dem_studies/summarize.py"), f], capture_output=True,
                             text=True, check=True).stdout.splitlines()
        d = dict(zip(out[0].split(","), out[1].split(",")))
        imax, imean, qp = stats(f)
        print(f"{s},{lab},{d['e_start']},{d['peak_ratio_wall']},{d['peak_ratio_lw']},{d['residual_ratio_wall']},"
              f"{d['residual_ratio_lw']},{d['eps_v_max_pct']},{d['eps1_at_eps_v_max']},{d['eps_v_end_pct']},"
              f"{d['p_sd_kPa']},{imean:.3e},{imax:.3e},{qp:.3f}")
