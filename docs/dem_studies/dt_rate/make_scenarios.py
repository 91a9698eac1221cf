#!/usr/bin/env python3
"""Scenarios of the time-step / loading-rate campaign (run_campaign.sh), made from the DEM
binary's own presets 'isotropic' and 'shear_p50' (so they carry that binary's preparation):
  dt<f>_{isotropic,shear_p50}.json : numerics.dt_factor = f in both runs
  I<I>_shear_p50.json              : the shear stage's inertial_number = I (dt_factor 0.1)
  python3 docs/dem_studies/dt_rate/make_scenarios.py DEM_BINARY [OUT_DIR]
OUT_DIR: default docs/dem_studies/dt_rate/scenarios (session 4's); session 7 wrote
docs/dem_studies/dt_rate_s7/scenarios from the binary of 1341c9c (fixed servo).
"""
import json, os, subprocess, sys

dem = sys.argv[1]
here = os.path.dirname(os.path.abspath(__file__))
out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "scenarios")
os.makedirs(out, exist_ok=True)
preset = {p: json.loads(subprocess.run([dem, "--print-preset", p], check=True, capture_output=True,
                                       text=True).stdout) for p in ("isotropic", "shear_p50")}


def write(name, j):
    with open(os.path.join(out, name + ".json"), "w") as f:
        json.dump(j, f, indent=1, sort_keys=True)
        f.write("\n")


for f in (0.05, 0.1, 0.2):
    for p, j in preset.items():
        j = json.loads(json.dumps(j))
        j["numerics"]["dt_factor"] = f
        j["description"] += f"; campaign dt_rate: numerics.dt_factor {f}"
        write(f"dt{f:g}_{p}", j)
for rate in ("3e-4", "3e-3"):
    j = json.loads(json.dumps(preset["shear_p50"]))
    shear = [s for s in j["stages"] if s["type"] == "shear"]
    assert len(shear) == 1 and shear[0]["inertial_number"] == 1e-3
    shear[0]["inertial_number"] = float(rate)
    j["description"] += f"; campaign dt_rate: shear inertial_number {rate}"
    write(f"I{rate}_shear_p50", j)
# Common-specimen variant of the time-step cases (pk_dt<f>): the same specimen for every dt,
# so that the difference is the time step's and not another realisation's. The isotropic run
# starts from the state at the end of dt0.1's 5 kPa hold (stages from that hold on), the
# shear run from the end of dt0.1's 50 kPa hold (re-settled at 50 kPa, then sheared); the
# packings (positions only: no velocities, no contact history) are given with --packing by
# run_campaign.sh.
for f in (0.05, 0.1, 0.2):
    j = json.loads(json.dumps(preset["isotropic"]))
    j["numerics"]["dt_factor"] = f
    j["stages"] = [s for s in j["stages"] if s["name"] != "prep"]
    assert j["stages"][0]["name"] == "iso_5kPa" and j["stages"][0]["reset_strain"]
    j["description"] += f"; campaign dt_rate: from the 5 kPa hold of dt0.1 (packing), numerics.dt_factor {f}"
    write(f"pk_dt{f:g}_isotropic", j)
    j = json.loads(json.dumps(preset["shear_p50"]))
    j["numerics"]["dt_factor"] = f
    hold = [s for s in j["stages"] if s["name"] == "iso_50kPa"][0]
    hold["reset_strain"] = True
    j["stages"] = [hold] + [s for s in j["stages"] if s["type"] == "shear"]
    j["description"] += f"; campaign dt_rate: from the 50 kPa hold of dt0.1's isotropic run (packing), numerics.dt_factor {f}"
    write(f"pk_dt{f:g}_shear_p50", j)
print("scenarios in", out)
