#!/usr/bin/env bash
# Regenerates the embedded default calibration from scratch:
#   DEM runs (microplast-dem) -> manifest -> microplast-calibrate run ->
#   calibration/data/default_calibration.json + calibration/data/fits/
#
#   calibration/analysis/regenerate_default.sh [--build DIR] [--work DIR] [--disks N] [--skip-dem]
#
# The committed default was made with --disks 800 (reduced specimens, see
# calibration/data/README.md); --disks 5651 runs the paper's specimen size
# (hours on 2 cores). The four DEM runs (isotropic with unload-reload cycles;
# constant-p shearing at 25, 50, 100 kPa) run in parallel; with 800 disks they
# took about 11 minutes wall on the 2 shared cores of the development machine,
# the calibration itself about 6 s. --skip-dem reuses the runs in --work.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build="$root/build/release"
work="${TMPDIR:-/tmp}/microplast_default"
disks=800
skip_dem=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --disks) disks="$2"; shift 2 ;;
    --skip-dem) skip_dem=1; shift ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
dem="$build/calibration/dem/microplast-dem"
cal="$build/calibration/analysis/microplast-calibrate"
[ -x "$cal" ] || { echo "missing $cal (build the project first)" >&2; exit 1; }
mkdir -p "$work"
t0=$(date +%s)

if [ "$skip_dem" = 0 ]; then
  [ -x "$dem" ] || { echo "missing $dem (build the project first)" >&2; exit 1; }
  # Scenarios: the DEM presets with the specimen size and output folder set;
  # shearing at 25 and 100 kPa from the shear_p50 preset with its p changed.
  "$dem" --print-preset isotropic > "$work/iso.json"
  "$dem" --print-preset shear_p50 > "$work/shear_p50.json"
  python3 - "$work" "$disks" <<'PY'
import json, sys
work, disks = sys.argv[1], int(sys.argv[2])
iso = json.load(open(f"{work}/iso.json"))
iso["specimen"]["n_particles"] = disks
iso["output"]["directory"] = f"{work}/iso"
json.dump(iso, open(f"{work}/iso.json", "w"), indent=1)
base = json.load(open(f"{work}/shear_p50.json"))
for kp in (25, 50, 100):
    j = json.loads(json.dumps(base))
    j["name"] = f"shear_p{kp}"
    j["specimen"]["n_particles"] = disks
    j["output"]["directory"] = f"{work}/shear_p{kp}"
    st = [s for s in j["stages"] if s["type"] != "shear"]
    shear = dict([s for s in base["stages"] if s["type"] == "shear"][0])
    if kp != 50:
        if kp < 50:
            st = [s for s in st if s["name"] in ("prep", "iso_5kPa")]
        st.append({"type": "isotropic", "name": f"iso_{kp}kPa", "p": kp * 1e3, "snapshot": True,
                   "min_steps": 5000, "unbalanced_tolerance": 0.002, "output_interval": 1000})
    shear["p"] = kp * 1e3
    st.append(shear)
    j["stages"] = st
    json.dump(j, open(f"{work}/shear_p{kp}.json", "w"), indent=1)
PY
  pids=()
  for s in iso shear_p25 shear_p50 shear_p100; do
    "$dem" --scenario "$work/$s.json" --no-vtu --no-figures --resume > "$work/$s.log" 2>&1 &
    pids+=($!)
  done
  for p in "${pids[@]}"; do wait "$p"; done
  echo "DEM runs done in $(( $(date +%s) - t0 )) s"
fi

# Inputs of the calibration, copied next to the manifest (and committed with the default).
in="$work/inputs"
rm -rf "$in"
mkdir -p "$in"
cp "$work/iso/isotropic.timeseries.csv" "$in/iso.timeseries.csv"
python3 - "$work" "$in" "$disks" <<'PY'
import json, shutil, sys, os
work, inp, disks = sys.argv[1], sys.argv[2], int(sys.argv[3])
stages = [l.split(":", 1)[1].split() for l in open(f"{inp}/iso.timeseries.csv") if l.startswith("# stages:")][0]
names = [s.split("=", 1)[1] for s in stages if not s.endswith("=prep")]
m = {"source": "dem", "seed": 1, "disks": disks, "p_ref": 50e3, "iso_p_min": 5e3, "ncl_p_min": 100e3,
     "scenario": f"microplast-dem presets 'isotropic' and 'shear_p50' with n_particles {disks} (walls, seed 1); "
                 "constant-p shearing at 25, 50, 100 kPa",
     "isotropic": [{"series": "iso.timeseries.csv", "stages": names, "reduce": "stage_end",
                    "p_starts": [5e3, 20e3, 50e3, 100e3, 200e3]}],
     "cycles": {"series": "iso.timeseries.csv", "stages": names, "reduce": "stage_end"},
     "shear": []}
if disks != 5651:
    m["notes"] = (f"Reduced DEM specimens of {disks} disks, not the paper's 5651 "
                  "(see calibration/data/fits/README.md).")
for kp in (25, 50, 100):
    d = f"{work}/shear_p{kp}"
    shutil.copy(f"{d}/shear_p{kp}.timeseries.csv", f"{inp}/shear_p{kp}.timeseries.csv")
    snaps = []
    for lab in ["start"] + [f"eps1_0.{k:03d}" for k in range(10, 101, 10)] + ["peak"]:
        src = f"{d}/shear_p{kp}_shear_{lab}.contacts.csv"
        if os.path.exists(src):
            shutil.copy(src, f"{inp}/shear_p{kp}_{lab}.contacts.csv")
            snaps.append(f"shear_p{kp}_{lab}.contacts.csv")
    m["shear"].append({"series": f"shear_p{kp}.timeseries.csv", "stages": ["shear"], "snapshots": snaps})
json.dump(m, open(f"{inp}/manifest.json", "w"), indent=1)
PY
"$cal" run --manifest "$in/manifest.json" --out "$work/out"

# Install as the embedded default.
data="$root/calibration/data"
mkdir -p "$data/fits"
rm -rf "$data/fits/inputs"
rm -f "$data/fits/"*.csv  # README.md (what the default was fitted from) is kept
cp "$work/out/fits/"*.csv "$data/fits/"
mkdir -p "$data/fits/inputs"
cp "$in/"* "$data/fits/inputs/"
cp "$work/out/paper_comparison.md" "$data/fits/paper_comparison.md"
"$cal" validate "$work/out/calibration.json" --copy-to "$data/default_calibration.json" > /dev/null
echo "default calibration regenerated in $(( $(date +%s) - t0 )) s: $data/default_calibration.json"
