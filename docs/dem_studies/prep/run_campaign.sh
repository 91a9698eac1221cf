#!/usr/bin/env bash
# Preparation study + per-size fits campaign (docs/dem.md, "Preparation", "kappa and n per case").
#   docs/dem_studies/prep/run_campaign.sh DEM_BINARY RUN_ROOT [case:disks:seed:preset ...]
# Each job writes RUN_ROOT/<case>_<disks>_s<seed>/{isotropic,shear_p50}_<disks>/ (the layout
# calibration/analysis/regenerate_default.sh --dem-dir expects) and appends
# "job,cpu_s,wall_s" to RUN_ROOT/times.csv. One run at a time, nice -n 10, resumable.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dem=$1; root=$2; shift 2
mkdir -p "$root"
[ -f "$root/times.csv" ] || echo "job,cpu_s,wall_s" > "$root/times.csv"
for job in "$@"; do
  IFS=: read -r case disks seed preset <<< "$job"
  dir="$root/${case}_${disks}_s${seed}/${preset}_${disks}"
  if [ -f "$dir/${preset}.final_packing.txt" ]; then echo "done already: $job"; continue; fi
  mkdir -p "$dir"
  echo "$(date -u +%H:%M:%S) start $job"
  /usr/bin/time -f "%U %S %e" -o "$dir/time.txt" nice -n 10 "$dem" --scenario "$here/scenarios/${case}_${preset}.json" \
    --n-particles "$disks" --seed "$seed" --output "$dir" --no-vtu --no-progress --resume > "$dir/log.txt" 2>&1
  read -r u s e < "$dir/time.txt"
  echo "$job,$(echo "$u + $s" | bc),$e" >> "$root/times.csv"
  echo "$(date -u +%H:%M:%S) done $job cpu $(echo "$u + $s" | bc) s wall $e s"
done
