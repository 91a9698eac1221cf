#!/usr/bin/env bash
# Build one program against a commit's (or the working tree's) material library.
#   material/bench/build_against_tree.sh COMMIT OUT_DIR PROGRAM.cpp BINARY [g++ options ...]
# COMMIT "" is the working tree; otherwise the commit's material/include and
# material/core are extracted once (git archive) into OUT_DIR/src_COMMIT.
# PROGRAM.cpp is compiled with -std=c++20 -DNDEBUG, Eigen, that tree's headers,
# its models.cpp and tables.cpp, then the options given (e.g. -O3, further -I).
# Used by count_instructions.sh and material/accuracy/fe_scenes/diagnose_s7.sh.
set -euo pipefail
commit=$1 out=$2 program=$3 bin=$4
shift 4
root=$(cd "$(dirname "$0")/../.." && pwd)
src=$root
if [ -n "$commit" ]; then
  src=$out/src_$commit
  if [ ! -d "$src/material/core" ]; then
    mkdir -p "$src"
    git -C "$root" archive "$commit" material/include material/core | tar -x -C "$src"
  fi
fi
g++ -std=c++20 -DNDEBUG -I/usr/include/eigen3 -I"$src/material/include" "$@" "$program" \
  "$src/material/core/src/models.cpp" "$src/material/core/src/tables.cpp" -o "$bin"
