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
  # -O1, as the AddressSanitizer documentation advises: session 24 measured, on this 2-core
  # machine, a clean build of 446 s and tests of 67 s at -O1 against 218 s and 390 s at -O0 (the
  # two Eigen-heavy tests of 225 and 185 s at -O0 take 33 and 24 s). Debug assertions stay on.
  cmake -S . -B "$SAN_DIR" -DCMAKE_BUILD_TYPE=Debug -DMICROPLAST_SANITIZE=ON -DMICROPLAST_WERROR=ON \
        "-DCMAKE_CXX_FLAGS_DEBUG=-g -O1" \
        -DMICROPLAST_WITH_DEALII=OFF -DMICROPLAST_WITH_CALIBRATION=OFF -DMICROPLAST_BUILD_BENCHMARKS=OFF
  cmake --build "$SAN_DIR" -j "${JOBS:-$(nproc)}"
  # ctest starts the longest tests first when it knows their costs (Testing/Temporary/
  # CTestCostData.txt, written by every run). A fresh build has none, so the file is seeded from
  # tests/ctest_costs_sanitize.txt, the costs of an unseeded run (session 23, at -O0: there the
  # 288 s test started last, and the suite took 541 s of wall time for 896 s of tests on 2 cores;
  # session 24 refreshed it at -O1: 81 s unseeded, 67 s seeded).
  mkdir -p "$SAN_DIR/Testing/Temporary"
  [ -f "$SAN_DIR/Testing/Temporary/CTestCostData.txt" ] ||
    cp tests/ctest_costs_sanitize.txt "$SAN_DIR/Testing/Temporary/CTestCostData.txt"
  (cd "$SAN_DIR" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
     ctest --output-on-failure -j "${JOBS:-$(nproc)}" -LE 'heavy|nosanitize|package' --timeout 900) \
    || san_status=$?
fi
# 1b. ThreadSanitizer build of the DEM's threaded-step tests (DemSpeedPaths: 1, 2 and 3
#     threads, rebuilds, a worker held back, checkpoints): the step is a lock-free task
#     protocol since session 10 (calibration/dem/src/simulation.cpp, ThreadTeam::run_step),
#     whose races only a race detector finds reliably. Only that test program is built
#     (session 10: 3-4 min to build and 150 s to run, 290 s CPU, on 2 shared cores).
#     MICROPLAST_SKIP_TSAN=1 skips it.
if [ "${MICROPLAST_SKIP_TSAN:-0}" != 1 ]; then
  TSAN_DIR=${TSAN_DIR:-build/tsan}
  cmake -S . -B "$TSAN_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMICROPLAST_WERROR=ON \
        -DCMAKE_CXX_FLAGS=-fsanitize=thread -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread \
        -DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=thread \
        -DMICROPLAST_WITH_DEALII=OFF -DMICROPLAST_BUILD_TESTS=ON -DMICROPLAST_BUILD_BENCHMARKS=OFF
  cmake --build "$TSAN_DIR" --target test_dem_speed_paths -j "${JOBS:-$(nproc)}"
  (cd "$TSAN_DIR" && TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
     ctest --output-on-failure -j "${JOBS:-$(nproc)}" -R '^DemSpeedPaths[.]' --timeout 900) \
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
  echo "test.sh: a sanitizer stage (AddressSanitizer/UBSan or ThreadSanitizer) FAILED (exit $san_status); see its output above"
  status=1
fi
exit $status
