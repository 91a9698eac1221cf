#!/usr/bin/env bash
# Side-by-side material-point benchmark: the working tree's material library
# against an older commit's, same compiler and flags (g++ -O3 -DNDEBUG, no
# -march: portable binaries), runs interleaved so that both see the same
# machine load, with the in-binary peer loop (reference/dependent_multiply_add_x1000).
#
#   material/bench/bench_against_commit.sh <commit> <out_dir> [rounds] [filter]
#
# Builds <out_dir>/bench_old (from `git archive <commit>`) and
# <out_dir>/bench_new, then runs `rounds` rounds (default 3) of
# old, new with --benchmark_repetitions=5 --benchmark_min_time=0.2 and
# JSON output <out_dir>/{old,new}_<round>.json; `uptime` is logged before
# and after every run in <out_dir>/load.txt. Summarise with
# material/bench/summarise_bench.py <out_dir>.
set -euo pipefail
commit=${1:?commit}
out=${2:?out_dir}
rounds=${3:-3}
filter=${4:-reference|plane_strain/plastic/implicit|3d/plastic/implicit|plane_strain/elastic/implicit}
root=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$out/old_src"
flags=(-std=c++20 -O3 -DNDEBUG -I/usr/include/eigen3)
if [ ! -x "$out/bench_old" ]; then
  git -C "$root" archive "$commit" material/include material/core material/bench | tar -x -C "$out/old_src"
  g++ "${flags[@]}" -I"$out/old_src/material/include" "$out/old_src/material/bench/material_bench.cpp" \
    "$out/old_src/material/core/src/models.cpp" "$out/old_src/material/core/src/tables.cpp" \
    -o "$out/bench_old" -lbenchmark -lpthread
fi
if [ ! -x "$out/bench_new" ]; then
  g++ "${flags[@]}" -I"$root/material/include" "$root/material/bench/material_bench.cpp" \
    "$root/material/core/src/models.cpp" "$root/material/core/src/tables.cpp" \
    -o "$out/bench_new" -lbenchmark -lpthread
fi
[ "${BUILD_ONLY:-0}" = 1 ] && exit 0
for r in $(seq 1 "$rounds"); do
  for v in old new; do
    echo "$(date -u +%T) $v round $r: $(uptime)" >> "$out/load.txt"
    "$out/bench_$v" --benchmark_filter="$filter" --benchmark_min_time=0.2 --benchmark_repetitions=5 \
      --benchmark_report_aggregates_only=true --benchmark_format=json > "$out/${v}_$r.json"
  done
done
echo "$(date -u +%T) end: $(uptime)" >> "$out/load.txt"
