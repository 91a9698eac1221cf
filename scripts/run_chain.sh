#!/usr/bin/env bash
# The main job, stage by stage (called by ./run.sh after the build).
#   run_chain.sh <build-dir> <results-dir>
# Each stage runs only if its program exists; the summary lists what ran,
# what was written, and what is not available yet.
set -uo pipefail
build=$(cd "$1" && pwd)
results=$(mkdir -p "$2" && cd "$2" && pwd)
root=$(cd "$(dirname "$0")/.." && pwd)
summary="$results/summary.txt"
: > "$summary.tmp"
failed=0

log() { echo "$*" | tee -a "$summary.tmp"; }

stage() {  # stage <name> <program> <args...>
  local name=$1 prog=$2; shift 2
  if [ ! -x "$prog" ]; then
    log "[not available] $name: $(basename "$prog") is not built in this version"
    return 0
  fi
  local t0
  t0=$(date +%s.%N)
  if "$prog" "$@" > "$results/$name.log" 2>&1; then
    log "[done] $name ($(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s, log: $name.log)"
  else
    log "[FAILED] $name: see $results/$name.log"
    failed=1
  fi
}

log "microplast run on $(date -u +%Y-%m-%dT%H:%M:%SZ)"
calib="$root/calibration/data/default_calibration.json"
if [ -f "$calib" ]; then
  log "calibration file: $calib"
else
  log "[not available] embedded default calibration ($calib) does not exist yet"
fi

# Stages join here as their modules land: scripts/stages.d/NN-name.sh, sourced
# in order, each calling `stage` (see above) with $build, $results, $calib.
for f in "$root"/scripts/stages.d/*.sh; do
  [ -f "$f" ] || continue
  # shellcheck source=/dev/null
  source "$f"
done

log ""
log "files written under $results:"
(cd "$results" && find . -type f ! -name 'summary.txt*' | sort | sed 's|^\./|  |') | tee -a "$summary.tmp"
mv "$summary.tmp" "$summary"
exit $failed
