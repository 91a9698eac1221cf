#!/usr/bin/env bash
# Builds the substep trace of docs/accuracy.md "Low mean stress" (explicit substepping at low p0) and runs it.
#   docs/accuracy/low_stress_trace/trace.sh BUILD_DIR P0 [WORK]
# BUILD_DIR: a configured build of this tree (for its generated version.cpp), e.g. build/dem.
# Writes WORK/trace_P0.txt (the substep lines) and prints the summary of summarize.py. ~45 s to build.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
build="$(cd "$1" && pwd)"
p0="$2"
work="${3:-/tmp/microplast-low-stress-trace}"
mkdir -p "$work"
rm -rf "$work/tree"
mkdir -p "$work/tree/material"
cp -r "$root/material/include" "$work/tree/material/include"
patch -s -p1 -d "$work/tree" < "$here/trace.patch"
M="$root/material"
g++ -std=c++20 -O2 -DNDEBUG -DMICROPLAST_SOURCE_DIR="\"$root\"" -I"$work/tree/material/include" -I"$M/io/include" -I"$M/driver/include" \
  -I"$M/support/include" -I/usr/include/eigen3 "$here/trace_main.cpp" "$M/core/src/models.cpp" "$M/core/src/tables.cpp" \
  "$M/io/src/parameter_file.cpp" "$M/driver/src/point_driver.cpp" "$M/driver/src/path_file.cpp" "$M"/support/src/*.cpp \
  "$build/material/support/generated/version.cpp" -o "$work/trace"
TRACE=1 "$work/trace" "$p0" 300 5000 2> "$work/trace_$p0.txt" || true
python3 "$here/summarize.py" "$work/trace_$p0.txt"
