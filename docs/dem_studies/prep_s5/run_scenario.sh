#!/usr/bin/env bash
# One scenario run of the session-5 preparation study, resumable, under nice -n 10, 1 thread,
# progress in RUN_DIR/log.txt, '%U %S %e' (CPU user, system, wall s) in RUN_DIR/time.txt.
#   docs/dem_studies/prep_s5/run_scenario.sh DEM_BINARY SCENARIO.json RUN_DIR [more options]
set -euo pipefail
dem=$1; scen=$2; out=$3; shift 3
mkdir -p "$out"
basename "$dem" > "$out/commit.txt"
cp "$scen" "$out/scenario.json"
/usr/bin/time -a -f "%U %S %e" -o "$out/time.txt" nice -n 10 "$dem" --scenario "$scen" \
  --output "$out" --no-vtu --no-figures --threads 1 --resume "$@" >> "$out/log.txt" 2>&1
echo "finished $(date -u +%H:%M)" >> "$out/log.txt"
