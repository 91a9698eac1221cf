#!/usr/bin/env bash
# Session-4 reruns with the new preparation: shear_p50 at 500 disks x seeds 1-3 and 1500 disks seed 1
# (one at a time), into RUN_ROOT/shear_p50_<N>_s<seed>/.
#   docs/dem_studies/runs_s4/run_item1.sh DEM_BINARY RUN_ROOT
set -euo pipefail
DEM=$1; ROOT=$2
here=$(dirname "$0")
for ns in "500 1" "500 2" "500 3" "1500 1"; do
  set -- $ns
  "$here/run_preset.sh" "$DEM" "$ROOT/shear_p50_$1_s$2" shear_p50 "$1" "$2" --no-figures
done
