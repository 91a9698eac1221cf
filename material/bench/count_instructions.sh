#!/usr/bin/env bash
# Instructions per Model::integrate() call (callgrind; load-independent).
#   material/bench/count_instructions.sh [commit] [out_dir]
# Without a commit: the working tree. Builds count_instructions.cpp against
# that tree's material/include + material/core (g++ -O3 -DNDEBUG, as
# bench_against_commit.sh), runs it under callgrind with N = 1000 and 3000
# calls and prints (Ir(3000) - Ir(1000)) / 2000 for each step.
set -euo pipefail
commit=${1:-}
out=${2:-$(mktemp -d)}
root=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$out"
bin=$out/count_${commit:-worktree}
"$root/material/bench/build_against_tree.sh" "$commit" "$out" "$root/material/bench/count_instructions.cpp" "$bin" -O3
for step in plastic elastic plastic3d tip; do
  ir() {
    valgrind --tool=callgrind --callgrind-out-file="$out/cg.$step.$1" "$bin" "$step" "$1" 2>&1 |
      sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
  }
  a=$(ir 1000)
  b=$(ir 3000)
  its=$("$bin" "$step" 1 | awk '{print $3}')
  echo "$step: $(( (b - a) / 2000 )) instructions per call, $its iterations (${commit:-working tree})"
done
