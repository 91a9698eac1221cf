#!/usr/bin/env bash
# Evidence for docs/accuracy/fe_meshed.md, session 7: forward Euler's drift as a stress distance,
# before and after the drift correction (return_mapping.hpp of 3a40b5e).
#
#   material/accuracy/fe_scenes/diagnose_s7.sh CALLS.csv [OUT] [COMMIT ...]
#
# CALLS.csv: fe_demo's recorded isotropic step 6 (diagnose_s6.sh, isotropic_record/calls.csv).
# For each COMMIT (default: 1341c9c = session 6's final forward Euler, and the working tree "")
# it builds forward_euler_drift_probe.cpp against that tree's material/include + material/core
# (g++ -O2 through material/bench/build_against_tree.sh, as count_instructions.sh) and runs its replay and tip parts.
# A few seconds of CPU per tree; nice -n 10.
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
calls=$(realpath "$1")
out=${2:-$(mktemp -d)}
shift $(( $# >= 2 ? 2 : 1 ))
commits=("$@")
[ ${#commits[@]} -gt 0 ] || commits=(1341c9c "")
mkdir -p "$out"
for c in "${commits[@]}"; do
  bin=$out/probe_${c:-worktree}
  nice -n 10 "$root/material/bench/build_against_tree.sh" "$c" "$out" \
    "$root/material/accuracy/fe_scenes/forward_euler_drift_probe.cpp" "$bin" -O2 -I"$root/material/accuracy/fe_scenes"
  echo "== forward Euler at ${c:-the working tree}"
  nice -n 10 "$bin" replay "$calls" 2
  nice -n 10 "$bin" tip 50e3
done
