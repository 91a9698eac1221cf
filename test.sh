#!/usr/bin/env bash
# ./test.sh : install what is missing, configure a Release build, build with
# both cores, run the whole suite through ctest. Exits non-zero on any failure.
#
# Environment: BUILD_DIR (default build/release), JOBS (default: nproc),
#              MICROPLAST_CMAKE_ARGS (extra configure arguments).
set -euo pipefail
cd "$(dirname "$0")"
start=$(date +%s)

./scripts/install_deps.sh
t_install=$(date +%s)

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

echo "test.sh: install $((t_install - start)) s, build $((t_build - t_install)) s, tests $((t_test - t_build)) s, total $((t_test - start)) s"
exit $status
