#!/usr/bin/env bash
# Session-4 paper runs at 5651 disks (seed 1) with the new preparation, one at a time:
# shear_p50, then isotropic (figures on, no VTU), into RUN_ROOT/<preset>_5651_s1/.
#   docs/dem_studies/runs_s4/run_5651.sh DEM_BINARY RUN_ROOT [PRESET ...]
set -euo pipefail
DEM=$1; ROOT=$2; shift 2
presets=("$@"); [ ${#presets[@]} -gt 0 ] || presets=(shear_p50 isotropic)
for p in "${presets[@]}"; do
  "$(dirname "$0")/run_preset.sh" "$DEM" "$ROOT/${p}_5651_s1" "$p" 5651 1
done
