#!/usr/bin/env bash
# One preset run of the session-4 campaign (new preparation wall law), resumable, under nice -n 10,
# with its progress in RUN_DIR/log.txt and CPU/wall seconds in RUN_DIR/time.txt.
#   docs/dem_studies/runs_s4/run_preset.sh DEM_BINARY RUN_DIR PRESET N SEED [more microplast-dem options, e.g. --no-figures]
# e.g. run_preset.sh /tmp/demphys_bin/microplast-dem-ac1e305 build/demphys_runs/shear_p50_20000 shear_p50 20000 1
# The binary is built from a clean `git archive <commit>` of the tree; its commit is written to RUN_DIR/commit.txt:
# the binary's name (microplast-dem-<commit>), or $COMMIT if set (e.g. COMMIT=microplast-dem-b39b654 for a
# binary kept as .../bin-b39b654/microplast-dem, the name /work/notes/s8/quiet.sh's pattern pauses).
set -euo pipefail
dem=$1; out=$2; preset=$3; n=$4; seed=$5; shift 5
mkdir -p "$out"
echo "${COMMIT:-$(basename "$dem")}" > "$out/commit.txt"
/usr/bin/time -a -f "%U %S %e" -o "$out/time.txt" nice -n 10 "$dem" --preset "$preset" --n-particles "$n" --seed "$seed" \
  --output "$out" --no-vtu --resume "$@" >> "$out/log.txt" 2>&1
echo "finished $(date -u +%H:%M)" >> "$out/log.txt"
