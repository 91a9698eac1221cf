#!/usr/bin/env bash
# Session 9: side-by-side timing of several microplast-dem-bench binaries (e.g. built from
# different commits) in interleaved rounds, the order of the binaries rotated every round so
# that no binary always runs first or last (docs/dem_speed.md, session 9, section 1).
#
#   scripts/bench_dem_ab.sh BENCH_A BENCH_B [BENCH_C ...]
# Environment: ROUNDS [20]  NSTEPS [5000]  WARMUP [1000]  THREADS [2]
#              EXTRA [extra bench options for every run, e.g. "--assignment static_interleaved"]
#              PACKING [/work/shared/bench/packing_5651.txt]
#              PIN [a command put before every run, e.g. "taskset -c 1": with THREADS=1 the
#              run otherwise lands on either vCPU, and on this VM their speeds differ by ~20 %,
#              which swamps a few-percent difference - session 14: 1.050 unpinned against
#              0.999 and 0.932 pinned to each CPU, the same two binaries]
# Prints per round the wall ns per particle-step of each binary (in the order given) and the
# load, then per binary the median, the median of its per-round ratios to the first binary
# and in how many rounds it was faster than the first.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 BENCH_A BENCH_B [BENCH_C ...]" >&2; exit 1; }
R=${ROUNDS:-20}; NS=${NSTEPS:-5000}; WU=${WARMUP:-1000}; T=${THREADS:-2}; EXTRA=${EXTRA:-}
pk=${PACKING:-/work/shared/bench/packing_5651.txt}
[ -r "$pk" ] || { echo "$0: packing $pk not readable" >&2; exit 1; }
for b in "$@"; do [ -x "$b" ] || { echo "$0: $b is not an executable microplast-dem-bench" >&2; exit 1; }; done
bins=("$@"); nb=${#bins[@]}
declare -A V
for r in $(seq 1 "$R"); do
  line="r$r"
  for o in $(seq 0 $((nb - 1))); do
    b=${bins[$(( (o + r) % nb ))]}
    # shellcheck disable=SC2086
    v=$(${PIN:-} "$b" "$pk" "$NS" --warmup "$WU" --threads "$T" $EXTRA | tail -n 1 | sed 's/^ns_per_particle_step=//')
    V[$b]="${V[$b]:-} $v"
  done
  for b in "${bins[@]}"; do line="$line $(printf %.2f "$(echo ${V[$b]} | awk '{print $NF}')")"; done
  echo "$line (load $(cut -d' ' -f1 /proc/loadavg))"
done
med() { tr ' ' '\n' | { grep -v '^$' || true; } | sort -g | awk '{v[NR]=$1} END{print v[int((NR+1)/2)]}'; }
first=$1
for b in "${bins[@]}"; do
  rat=$(paste <(echo ${V[$b]} | tr ' ' '\n') <(echo ${V[$first]} | tr ' ' '\n') | awk '{printf "%.3f ", $1/$2}')
  echo "$b: median $(echo ${V[$b]} | med) ratio-to-first median $(echo $rat | med) faster-rounds $(echo $rat | tr ' ' '\n' | awk '$1<1{n++} END{print n+0}')/$R"
done
