#!/usr/bin/env bash
# Regenerates the embedded default calibration FROM SCRATCH, DEM runs included:
#   microplast-dem presets (isotropic 5 kPa -> 1 MPa with holds and unload-reload
#   cycles; constant-p shearing at 50, 100, 200 kPa, each from its own preparation)
#   -> <dem-dir>/isotropic_<N>/, <dem-dir>/shear_p<kPa>_<N>/
#   -> calibration/analysis/regenerate_default.sh --disks N --dem-dir <dem-dir>
#
#   calibration/analysis/regenerate_from_scratch.sh [--build DIR] [--disks N] [--dem-dir DIR] [--jobs J] [--dry-run]
#
# --disks N     specimen size (default 5651, the paper's)
# --dem-dir DIR where the DEM data sets go (default calibration/data/dem: the committed
#               data are overwritten, which is what "from scratch" means; pass a scratch
#               folder with --dry-run to compare instead)
# --jobs J      DEM runs at a time (default 2, one per core)
# --dry-run     fit into a temporary folder, do not install the calibration
# Runs are resumable: an interrupted run restarts from its checkpoint (--resume).
# Cost: at 5651 disks the four runs are ~1.1M steps each except the isotropic one;
# docs/calibration.md gives the measured times.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build="$root/build/release"
disks=5651
dem_dir="$root/calibration/data/dem"
jobs=2
dry=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --disks) disks="$2"; shift 2 ;;
    --dem-dir) mkdir -p "$2"; dem_dir=$(cd "$2" && pwd); shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --dry-run) dry=(--dry-run); shift ;;
    *) echo "unknown option $1 (options: --build DIR --disks N --dem-dir DIR --jobs J --dry-run)" >&2; exit 2 ;;
  esac
done
dem="$build/calibration/dem/microplast-dem"
[ -x "$dem" ] || { echo "missing $dem (build the target microplast-dem first, or pass --build)" >&2; exit 1; }
t0=$(date +%s)
scen="$dem_dir/scenarios_$disks"
mkdir -p "$scen"
"$dem" --print-preset isotropic > "$scen/isotropic.json"
"$dem" --print-preset shear_p50 > "$scen/shear_p50_base.json"
# Scenarios: the presets with the specimen size; shearing at 100 and 200 kPa is the
# shear_p50 preset with an isotropic hold added at that p and the shear stage's p changed.
python3 - "$scen" "$dem_dir" "$disks" <<'PY'
import json, sys
scen, dem_dir, disks = sys.argv[1], sys.argv[2], int(sys.argv[3])
iso = json.load(open(f"{scen}/isotropic.json"))
iso["specimen"]["n_particles"] = disks
iso["output"]["directory"] = f"{dem_dir}/isotropic_{disks}"
json.dump(iso, open(f"{scen}/isotropic.json", "w"), indent=1)
base = json.load(open(f"{scen}/shear_p50_base.json"))
for kp in (50, 100, 200):
    j = json.loads(json.dumps(base))
    j["name"] = f"shear_p{kp}"
    j["specimen"]["n_particles"] = disks
    j["output"]["directory"] = f"{dem_dir}/shear_p{kp}_{disks}"
    st = [s for s in j["stages"] if s["type"] != "shear"]
    shear = dict([s for s in base["stages"] if s["type"] == "shear"][0])
    if kp != 50:
        st.append({"type": "isotropic", "name": f"iso_{kp}kPa", "p": kp * 1e3, "snapshot": True,
                   "min_steps": 5000, "unbalanced_tolerance": 0.002, "output_interval": 1000})
    shear["p"] = kp * 1e3
    st.append(shear)
    j["stages"] = st
    json.dump(j, open(f"{scen}/shear_p{kp}.json", "w"), indent=1)
PY
running=0
for s in isotropic shear_p50 shear_p100 shear_p200; do
  echo "DEM: $s ($disks disks) -> log $scen/$s.log"
  "$dem" --scenario "$scen/$s.json" --no-vtu --no-progress --resume > "$scen/$s.log" 2>&1 &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then wait -n || { echo "a DEM run failed (logs in $scen)" >&2; exit 1; }; running=$((running - 1)); fi
done
while [ "$running" -gt 0 ]; do
  wait -n || { echo "a DEM run failed (logs in $scen)" >&2; exit 1; }
  running=$((running - 1))
done
t1=$(date +%s)
echo "DEM runs done in $((t1 - t0)) s wall"
"$root/calibration/analysis/regenerate_default.sh" --build "$build" --disks "$disks" --dem-dir "$dem_dir" "${dry[@]}"
echo "regenerate_from_scratch: DEM $((t1 - t0)) s, calibration $(( $(date +%s) - t1 )) s, total $(( $(date +%s) - t0 )) s"
