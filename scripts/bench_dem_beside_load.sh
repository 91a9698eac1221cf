#!/usr/bin/env bash
# Session 10: the 2-thread DEM step beside another busy process (docs/dem_speed.md, session
# 10): scripts/bench_dem_ab.sh's rotated rounds of several microplast-dem-bench binaries,
# run while a foreign load occupies the machine -
#   LOAD=busy : nice -n 10 sh -c 'while :; do :; done' (one niced busy loop, default)
#   LOAD=dem  : a niced 1-thread DEM run (LOAD_DEM, default the first binary's microplast-dem,
#               5651-disk isotropic preset, output in a temporary directory)
# The load starts LOAD_DELAY seconds (default 1) before the first run and is killed at the end.
#
#   scripts/bench_dem_beside_load.sh BENCH_A BENCH_B [BENCH_C ...]
# Environment: LOAD [busy]  LOAD_DEM  LOAD_DELAY [1]  and bench_dem_ab.sh's ROUNDS [8] NSTEPS
#              WARMUP THREADS EXTRA PACKING
# A copy of the DEM binary under another name (e.g. cp microplast-dem /tmp/loaddem; LOAD_DEM=
# /tmp/loaddem) keeps the load running when a pause helper stops processes by name.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 BENCH_A BENCH_B [BENCH_C ...]" >&2; exit 1; }
root=$(cd "$(dirname "$0")/.." && pwd)
LOAD=${LOAD:-busy}; delay=${LOAD_DELAY:-1}
tmp=$(mktemp -d)
case "$LOAD" in
  busy) nice -n 10 sh -c 'while :; do :; done' & ;;
  dem)
    dem=${LOAD_DEM:-$(dirname "$1")/microplast-dem}
    [ -x "$dem" ] || { echo "$0: LOAD_DEM $dem is not an executable microplast-dem" >&2; exit 1; }
    nice -n 10 "$dem" --preset isotropic --n-particles 5651 --seed 1 --no-vtu --no-figures --no-progress \
      --threads 1 --output "$tmp/iso" > "$tmp/load.log" 2>&1 & ;;
  *) echo "$0: LOAD must be busy or dem (got '$LOAD')" >&2; exit 1 ;;
esac
lp=$!
trap 'kill $lp 2>/dev/null || true; wait $lp 2>/dev/null || true; rm -rf "$tmp"' EXIT
sleep "$delay"
echo "load: $LOAD (pid $lp, nice 10), started ${delay} s before the first run"
ROUNDS=${ROUNDS:-8} "$root/scripts/bench_dem_ab.sh" "$@"
