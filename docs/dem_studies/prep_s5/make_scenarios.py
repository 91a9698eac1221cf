#!/usr/bin/env python3
"""Scenario files of the session-5 preparation study (docs/dem.md, "Preparation that contracts
(session 5)"): the preset `shear_p50` (or `isotropic`, ...) of `microplast-dem --print-preset` with
only its preparation stage `prep` changed -- the preparation friction of the disks and walls and
the approach speed of the session-4 wall law -- and Table 1's 16 deg with smooth walls restored
from the first hold `iso_5kPa` on. Table 1 (k_n, k_s, eta, the working friction) is not touched.

  python3 docs/dem_studies/prep_s5/make_scenarios.py DEM_BINARY OUTDIR N CASE[:PRESET] ...
writes OUTDIR/<case>_<preset>_<N>.json (preset default shear_p50)."""
import json, os, subprocess, sys

# case -> (disk friction of prep [deg], wall friction of prep [deg], approach_wall_speed [m/s] or None = default 0.041,
#          approach_void_ratio or None = default 0.35)
CASES = {
    "f16": (16.0, 0.0, None, None),       # the session-4 presets
    "f16w16": (16.0, 16.0, None, None),
    "f20w20": (20.0, 20.0, None, None),
    "f30w30": (30.0, 30.0, None, None),
    "f45w45": (45.0, 45.0, None, None),
    "f16fast": (16.0, 0.0, 0.12, None),   # approach 3x faster (the session-3 speed at 1500 disks ~ 0.07 m/s)
    "f30w30fast": (30.0, 30.0, 0.12, None),
    "f30w30vfast": (30.0, 30.0, 0.3, None),
    "f45w45fast": (45.0, 45.0, 0.12, None),
}


def scenario(dem, preset, case, n):
    j = json.loads(subprocess.run([dem, "--print-preset", preset], capture_output=True, text=True, check=True).stdout)
    phi, phi_w, v_app, e_app = CASES[case]
    j["name"] = preset
    j["specimen"]["n_particles"] = n
    prep, hold = j["stages"][0], j["stages"][1]
    assert prep["name"] == "prep" and hold["name"] == "iso_5kPa"
    prep["friction_angle_deg"] = phi
    prep["wall_friction_angle_deg"] = phi_w
    if v_app is not None:
        prep["approach_wall_speed"] = v_app
    if e_app is not None:
        prep["approach_void_ratio"] = e_app
    hold["friction_angle_deg"] = 16.0
    hold["wall_friction_angle_deg"] = 0.0
    j["description"] = j.get("description", "") + "; preparation case %s (prep friction %g deg, walls %g deg%s)" % (
        case, phi, phi_w, "" if v_app is None else ", approach %g m/s" % v_app)
    return j


if __name__ == "__main__":
    dem, out, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    os.makedirs(out, exist_ok=True)
    for arg in sys.argv[4:]:
        case, _, preset = arg.partition(":")
        preset = preset or "shear_p50"
        path = os.path.join(out, "%s_%s_%d.json" % (case, preset, n))
        with open(path, "w") as f:
            json.dump(scenario(dem, preset, case, n), f, indent=1)
        print(path)
