# shellcheck shell=bash
# Sourced by bench_dem_ceiling.sh, bench_dem_threads_diag.sh and bench_dem_threads_sharing.sh
# (with the script's first argument): sets root (the repository), build (argument 1, default
# build/dem), bench (BENCH, default <build>/calibration/dem/microplast-dem-bench; exits if it is
# not an executable) and packing (SHARED, default /work/shared/bench, /packing_5651.txt).
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(cd "${1:-$root/build/dem}" && pwd)
bench=${BENCH:-$build/calibration/dem/microplast-dem-bench}
[ -x "$bench" ] || { echo "microplast-dem-bench not found: $bench" >&2; exit 1; }
packing=${SHARED:-/work/shared/bench}/packing_5651.txt
