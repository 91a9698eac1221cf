#!/usr/bin/env python3
"""Scenario of the start-of-shearing study (session 9): a packing re-held at 50 kPa, then constant-p
shearing to a small strain.
    python3 scen.py OUT.json PACKING INERTIAL_NUMBER OUTPUT_INTERVAL AXIAL_STRAIN [NUMERICS_JSON] [SHEAR_STAGE_JSON]
The hold is the one of calibration/data/dem/shear_p50_5651/shear_p50_from_iso.json (min 5000 steps,
unbalanced 0.002); the shear stage is the shear_p50 preset's (servo gain 3) without snapshots.
NUMERICS_JSON adds numerics fields, e.g. '{"shear_start_ramp": 0, "servo_max_strain": 0}' (the old start)."""
import json, sys
out, pack, I, oi, strain = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
num = json.loads(sys.argv[6]) if len(sys.argv) > 6 else {}
extra = json.loads(sys.argv[7]) if len(sys.argv) > 7 else {}
j = {"name": "s", "specimen": {"packing": pack, "boundary": "walls"},
     "numerics": dict({"dt_factor": 0.1, "threads": 1, "checkpoint_interval": 0}, **num),
     "output": {"directory": out.replace('.json', ''), "vtu": False, "figures": False, "progress": True},
     "stages": [{"type": "isotropic", "name": "hold", "p": 5e4, "min_steps": 5000, "max_steps": 400000,
                 "unbalanced_tolerance": 0.002, "reset_strain": True, "output_interval": 1000},
                dict({"type": "shear", "name": "shear", "control": "constant_p", "p": 5e4, "axial_strain": strain,
                      "inertial_number": I, "servo_gain": 3.0, "output_interval": oi, "snapshot_interval": 0,
                      "snapshot_start": False, "snapshot_peak": False}, **extra)]}
json.dump(j, open(out, 'w'), indent=1)
