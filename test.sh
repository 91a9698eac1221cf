#!/usr/bin/env bash
# ./test.sh : install what is missing, configure a Release build, build with
# both cores, run the whole suite through ctest. Exits non-zero on any failure.
#
# Environment: BUILD_DIR (default build/release), JOBS (default: nproc),
#              MICROPLAST_CMAKE_ARGS (extra configure arguments).
set -euo pipefail
cd "$(dirname "$0")"
start=$(date +%s)
san_status=0

./scripts/install_deps.sh
t_install=$(date +%s)

# 1. Debug + AddressSanitizer/UBSan build of the parts that are cheap to
#    sanitize (material/ and its tests; no deal.II, no DEM), run first so that
#    the last ctest summary printed is the full Release suite's.
#    MICROPLAST_SKIP_SANITIZE=1 skips it.
if [ "${MICROPLAST_SKIP_SANITIZE:-0}" != 1 ]; then
  SAN_DIR=${SAN_DIR:-build/sanitize}
  cmake -S . -B "$SAN_DIR" -DCMAKE_BUILD_TYPE=Debug -DMICROPLAST_SANITIZE=ON -DMICROPLAST_WERROR=ON \
        -DMICROPLAST_WITH_DEALII=OFF -DMICROPLAST_WITH_CALIBRATION=OFF -DMICROPLAST_BUILD_BENCHMARKS=OFF
  cmake --build "$SAN_DIR" -j "${JOBS:-$(nproc)}"
  (cd "$SAN_DIR" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
     ctest --output-on-failure -j "${JOBS:-$(nproc)}" -LE 'heavy|nosanitize|package' --timeout 900) \
    || san_status=$?
fi
t_san=$(date +%s)

# 2. Release build and the whole suite.
BUILD_DIR=${BUILD_DIR:-build/release}
JOBS=${JOBS:-$(nproc)}
# shellcheck disable=SC2086
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DMICROPLAST_WERROR=ON \
      -DMICROPLAST_BUILD_TESTS=ON ${MICROPLAST_CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j "$JOBS"
t_build=$(date +%s)

status=0
(cd "$BUILD_DIR" && ctest --output-on-failure -j "$JOBS" --timeout 1500) || status=$?
t_test=$(date +%s)

echo "test.sh: install $((t_install - start)) s, sanitizer stage $((t_san - t_install)) s, release build $((t_build - t_san)) s, release tests $((t_test - t_build)) s, total $((t_test - start)) s"
if [ "$san_status" != 0 ]; then
  echo "test.sh: the sanitizer stage FAILED (exit $san_status); see its output above"
  status=1
fi
exit $status
