#!/usr/bin/env bash
# ./run.sh : install what is missing, build, and run the main job end to end on
# the embedded default calibration, writing CSV, PNG and a summary under
# results/ (or $RESULTS_DIR).
#
# Chain: calibration file -> material-point driver (DEM path) -> FE demo ->
# comparison figures. A stage whose program is not built yet is reported as
# "not available", never as done.
set -euo pipefail
cd "$(dirname "$0")"
root=$(pwd)

./scripts/install_deps.sh
BUILD_DIR=${BUILD_DIR:-build/release}
# A fresh build directory is configured without the tests (faster); one that ./test.sh has
# configured keeps them (its test programs are already built, and `ctest` there keeps working).
if [ -f "$BUILD_DIR/CMakeCache.txt" ]; then
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
else
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DMICROPLAST_BUILD_TESTS=OFF >/dev/null
fi
cmake --build "$BUILD_DIR" -j "$(nproc)"

RESULTS_DIR=${RESULTS_DIR:-results}
mkdir -p "$RESULTS_DIR"
exec "$root/scripts/run_chain.sh" "$BUILD_DIR" "$RESULTS_DIR"
