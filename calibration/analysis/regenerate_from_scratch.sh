#!/usr/bin/env bash
# Regenerates the embedded default calibration FROM SCRATCH, DEM runs included:
#   microplast-dem presets isotropic, shear_p50, shear_p100, shear_p200 (1 thread, each from the gas)
#   for seeds 1..K -> <dem-dir>/isotropic_<N>/, <dem-dir>/shear_p<kPa>_<N>/ (seed 1) and
#   <dem-dir>/isotropic_<N>_seed<s>/, <dem-dir>/shear_p<kPa>_<N>_seed<s>/ (seeds 2..K)
#   -> calibration/analysis/regenerate_default.sh --disks N --dem-dir <dem-dir>
#      --extra-isotropic <the isotropic runs of seeds 2..K> --extra-shear <their shear runs>
#
#   calibration/analysis/regenerate_from_scratch.sh [--build DIR] [--disks N] [--seeds K] [--dem-dir DIR] [--jobs J] [--dry-run] [--work DIR]
#
# --disks N     specimen size (default 5651, the paper's)
# --seeds K     specimen seeds 1..K (default 5: the embedded default pools seeds 1-5, session 16;
#               --seeds 1 is the single-realisation fit of sessions 2-15's script)
# --dem-dir DIR where the DEM data sets go (default calibration/data/dem: data sets of these names
#               are overwritten, which is what "from scratch" means; pass a scratch folder with
#               --dry-run to compare instead)
# --jobs J      DEM runs at a time (default 2, one per core)
# --dry-run     fit into a temporary folder (or --work DIR), do not install the calibration
# --work DIR    regenerate_default.sh's folder for the manifest and the fit: DIR/inputs/manifest.json,
#               DIR/out/calibration.json and DIR/out/fits/ (default: a temporary folder); with --dry-run
#               this is how a user keeps a calibration of their own DEM runs
# Runs are resumable: an interrupted run restarts from its checkpoint (--resume).
# Each run is the preset of the committed data sets behind the default (1 thread), so at 5651 disks
# and 5 seeds the runs equal them, and the fit equals the installed default to 1e-11 except the
# elastic-network moduli: the fresh shear folders keep the particle files of their hydrostatic
# snapshots, so the network has 18 snapshots instead of 3 (nu +0.45 %; docs/calibration.md, "Session 16:
# the embedded default from scratch"). Cost: 4 K runs, 2669 s at 5651 disks and K = 5 on 2 cores.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build="$root/build/release"
disks=5651
seeds=5
dem_dir="$root/calibration/data/dem"
jobs=2
dry=()
work=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --disks) disks="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --dem-dir) mkdir -p "$2"; dem_dir=$(cd "$2" && pwd); shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --dry-run) dry=(--dry-run); shift ;;
    --work) mkdir -p "$2"; work=(--work "$(cd "$2" && pwd)"); shift 2 ;;
    *) echo "unknown option $1 (options: --build DIR --disks N --seeds K --dem-dir DIR --jobs J --dry-run --work DIR)" >&2; exit 2 ;;
  esac
done
[[ "$seeds" =~ ^[0-9]+$ ]] && [ "$seeds" -ge 1 ] && [ "$seeds" -le 100 ] || { echo "--seeds $seeds: an integer in [1, 100]" >&2; exit 2; }
dem="$build/calibration/dem/microplast-dem"
[ -x "$dem" ] || { echo "missing $dem (build the target microplast-dem first, or pass --build)" >&2; exit 1; }
t0=$(date +%s)
logs="$dem_dir/logs_$disks"
mkdir -p "$logs"
extra=()
running=0
for seed in $(seq 1 "$seeds"); do
  sfx=""
  [ "$seed" = 1 ] || sfx="_seed$seed"
  for preset in isotropic shear_p50 shear_p100 shear_p200; do
    case "$preset" in isotropic) d="$dem_dir/isotropic_$disks$sfx" ;; *) d="$dem_dir/${preset}_$disks$sfx" ;; esac
    if [ "$seed" != 1 ]; then
      case "$preset" in isotropic) extra+=(--extra-isotropic "$d") ;; *) extra+=(--extra-shear "$d") ;; esac
    fi
    echo "DEM: $preset, $disks disks, seed $seed -> $d (log $logs/$preset$sfx.log)"
    "$dem" --preset "$preset" --n-particles "$disks" --seed "$seed" --threads 1 --output "$d" \
      --no-vtu --no-progress --resume > "$logs/$preset$sfx.log" 2>&1 &
    running=$((running + 1))
    if [ "$running" -ge "$jobs" ]; then wait -n || { echo "a DEM run failed (logs in $logs)" >&2; exit 1; }; running=$((running - 1)); fi
  done
done
while [ "$running" -gt 0 ]; do
  wait -n || { echo "a DEM run failed (logs in $logs)" >&2; exit 1; }
  running=$((running - 1))
done
t1=$(date +%s)
echo "DEM runs done in $((t1 - t0)) s wall"
"$root/calibration/analysis/regenerate_default.sh" --build "$build" --disks "$disks" --dem-dir "$dem_dir" "${extra[@]}" "${dry[@]}" "${work[@]}"
echo "regenerate_from_scratch: DEM $((t1 - t0)) s, calibration $(( $(date +%s) - t1 )) s, total $(( $(date +%s) - t0 )) s"
