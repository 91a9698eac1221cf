#!/usr/bin/env python3
"""Scenario files of the preparation study (docs/dem.md, "Preparation").

For every preparation case: the presets `isotropic` (Fig. 2: holds 5 kPa -> 1 MPa,
unload-reload at 100, 400, 1000 kPa) and `shear_p50` (Fig. 3: holds 5, 20, 50 kPa,
constant p = 50 kPa to eps1 = 10 %) of `microplast-dem --print-preset`, with the
preparation stage `prep` (compaction of the generated gas to 5 kPa) run at the
preparation friction (and wall friction), and the working friction (Table 1, 16 deg,
smooth walls) restored from the first hold `iso_5kPa` on. Nothing else changes.

  python3 docs/dem_studies/prep/make_scenarios.py BUILD/calibration/dem/microplast-dem OUTDIR
writes OUTDIR/<case>_{isotropic,shear_p50}.json.
"""
import json, os, subprocess, sys

# case -> (preparation friction angle of the disks [deg], of the walls [deg], prep max_steps)
# At low friction the compacted packing does not settle at 5 kPa within the preset's
# preparation (frictionless, 1500 disks: jammed at e = 0.196 after 320k steps, then p
# oscillates between 3 and 160 kPa with unbalanced ratio 0.1-0.3 for > 1.3M steps: sliding
# contacts have no tangential dashpot), so the preparation stage is cut after max_steps
# and the packing settles in the first hold at the working friction.
CASES = {
    "f00": (0.0, 0.0, 600000),
    "f05": (5.0, 0.0, 800000),
    "f10": (10.0, 0.0, 800000),
    "f16": (16.0, 0.0, None),   # the presets as they are (working friction throughout)
    "f30w30": (30.0, 30.0, 1500000),
    "f60w60": (60.0, 60.0, 1500000),
}
# frictional platens during shearing (wall friction angle of the shear stage, deg), the
# preparation of the case named before the underscore: "wall and platen effects" (DESIGN.md)
SHEAR_WALLS = {"f16sw16": ("f16", 16.0), "f05sw16": ("f05", 16.0)}


def scenario(dem, preset, case):
    if case in SHEAR_WALLS:
        base, phi_sw = SHEAR_WALLS[case]
        j = scenario(dem, preset, base)
        for st in j["stages"]:
            if st["type"] == "shear":
                st["wall_friction_angle_deg"] = phi_sw
        j["description"] += f"; walls at friction {phi_sw:g} deg during shearing (frictional platens)"
        return j
    phi, phi_w, max_steps = CASES[case]
    j = json.loads(subprocess.run([dem, "--print-preset", preset], check=True, capture_output=True, text=True).stdout)
    st = j["stages"]
    assert st[0]["name"] == "prep" and st[1]["name"] == "iso_5kPa", "preset layout changed"
    if (phi, phi_w) != (16.0, 0.0):
        st[0]["friction_angle_deg"] = phi
        st[0]["wall_friction_angle_deg"] = phi_w
        st[1]["friction_angle_deg"] = 16.0
        st[1]["wall_friction_angle_deg"] = 0.0
    if max_steps:
        st[0]["max_steps"] = max_steps
    j["description"] = (j.get("description", "") + f"; preparation at friction {phi:g} deg, walls {phi_w:g} deg, "
                        "working friction 16 deg and smooth walls from iso_5kPa on")
    return j


if __name__ == "__main__":
    dem, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    for case in list(CASES) + list(SHEAR_WALLS):
        for preset in (("isotropic", "shear_p50") if case in CASES else ("shear_p50",)):
            with open(os.path.join(out, f"{case}_{preset}.json"), "w") as f:
                json.dump(scenario(dem, preset, case), f, indent=1)
    print(f"{2 * len(CASES) + len(SHEAR_WALLS)} scenarios in {out}")
