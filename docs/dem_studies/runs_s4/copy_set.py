#!/usr/bin/env python3
"""Copies a finished run of run_preset.sh into a committed data set, as session 2 did for
calibration/data/dem/*_5651: time series, hold ends, figures (Fig. 2/3 CSV + PNG, force-chain PNGs),
final packing, the commit of the binary, and the contact snapshots rounded to 10 significant digits
(the program writes 17); particle files, force-chain CSVs, the checkpoint and the log stay behind.
    python3 docs/dem_studies/runs_s4/copy_set.py RUN_DIR DATA_DIR"""
import glob, os, shutil, sys

src, dst = sys.argv[1], sys.argv[2]
os.makedirs(dst, exist_ok=True)


def rounded(field):
    try:
        v = float(field)
    except ValueError:
        return field
    return field if field.lstrip("-").isdigit() else "%.10g" % v


for f in sorted(os.listdir(src)):
    p = os.path.join(src, f)
    if f.endswith(".contacts.csv"):
        with open(p) as i, open(os.path.join(dst, f), "w") as o:
            for line in i:
                if line.startswith("#") or line[:1].isalpha():  # comments and the column names
                    o.write(line)
                    continue
                o.write(",".join(rounded(x) for x in line.rstrip("\n").split(",")) + "\n")
    elif (f.endswith((".timeseries.csv", ".elgp.csv", ".final_packing.txt", "commit.txt", "time.txt"))
          or ".fig2_elgp" in f or ".fig3" in f or f.endswith(".forcechain.png")):
        shutil.copyfile(p, os.path.join(dst, f))
print("copied", len(os.listdir(dst)), "files to", dst)
