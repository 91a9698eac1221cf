#!/usr/bin/env python3
"""Scenarios of the time-step / loading-rate campaign (run_campaign.sh), made from the DEM
binary's own presets 'isotropic' and 'shear_p50' (so they carry that binary's preparation):
  dt<f>_{isotropic,shear_p50}.json : numerics.dt_factor = f in both runs
  I<I>_shear_p50.json              : the shear stage's inertial_number = I (dt_factor 0.1)
  python3 docs/dem_studies/dt_rate/make_scenarios.py DEM_BINARY
"""
import json, os, subprocess, sys

dem = sys.argv[1]
here = os.path.dirname(os.path.abspath(__file__))
out = os.path.join(here, "scenarios")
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
print("scenarios in", out)
