#!/usr/bin/env python3
"""Why the servo holds p less tightly row by row at the presets' slower shear rate (session 16): the 5651-disk
shear_p50 preset at an axial inertial number of 1e-3 and 7e-4, seeds 1-5 (the time series of
docs/dem_studies/set_s15/rate_seeds/table.py). Per run, over the shear stage: the sample sd of the rows' p,
sigma_1, sigma_3 and p_contact (rows of 1000 steps, the same time at both rates), and the sd of p averaged
over windows of equal axial strain (0.25 % of eps_1). Run from the repository root:
    python3 docs/dem_studies/set_s16/p_sd_windows.py docs/dem_studies/set_s16/p_sd_windows.csv"""
import os, statistics as st, sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "../../.."))
sys.path.insert(0, os.path.join(ROOT, "docs/dem_studies"))
from study_csv import last_stage, rows_of, write_table  # noqa: E402

RATE = os.path.join(ROOT, "docs/dem_studies/set_s15/rate_seeds")
W = 0.0025
rows = []
for s in range(1, 6):
    for tag, lab in (("i10", "1e-3"), ("i7", "7e-4")):
        f = (os.path.join(ROOT, "calibration/data/dem", "shear_p50_5651_" + ("s10" if tag == "i10" else "s15"),
                          "shear_p50.timeseries.csv") if s == 1 else os.path.join(RATE, f"shear_p50_seed{s}_{tag}.timeseries.csv"))
        sh = last_stage(rows_of(f))
        col = lambda k, sc=1e-3: [float(x[k]) * sc for x in sh]
        e1 = col("eps_1", 1.0)
        g = {}
        for a, p in zip(e1, col("p")):
            g.setdefault(int((a - e1[0]) / W), []).append(p)
        rows.append({"seed": s, "I_axial": lab, "rows": len(sh), "eps_1_per_row": "%.3e" % ((e1[-1] - e1[0]) / (len(sh) - 1)),
                     "sd_p_row_kPa": "%.2f" % st.stdev(col("p")), "sd_sigma_1_row_kPa": "%.2f" % st.stdev(col("sigma_1")),
                     "sd_sigma_3_row_kPa": "%.2f" % st.stdev(col("sigma_3")), "sd_p_contact_row_kPa": "%.2f" % st.stdev(col("p_contact")),
                     "sd_p_window_kPa": "%.2f" % st.stdev([st.mean(v) for _, v in sorted(g.items())])})
write_table(sys.argv[1], "python3 docs/dem_studies/set_s16/p_sd_windows.py " + sys.argv[1], rows)
for lab in ("1e-3", "7e-4"):
    sel = [x for x in rows if x["I_axial"] == lab]
    print(lab, " ".join("%s %.2f" % (k, st.mean(float(x[k]) for x in sel)) for k in sel[0] if k.startswith("sd_")))
