#!/usr/bin/env bash
# Where the 2-thread DEM step loses against two independent processes (docs/dem_speed.md,
# sessions 6-7): interleaved rounds on the benchmark packing, every run with its step times
# (microplast-dem-bench --step-times: median step, stall excess = share of the wall time in
# steps longer than 2x the median, beyond the median) and, on 2 threads, the force shares
# each thread took per step (t0 shares/disk fraction), per round
#   1 thread | 2 threads (default: 16 shares claimed at run time) | 2 threads, 8 shares |
#   2 threads, 32 shares | 2 threads, 2 shares (one fixed half per thread: the session-6
#   split) | 2 threads pinned (MICROPLAST_DEM_PIN=1) | [peer 2 threads] |
#   2 threads --profile (per-thread busy time, mid-step barrier wait, shares)
# and the medians. Quick: NSTEPS 10000 after 2000 warm-up steps, about 10 s per round.
#
#   scripts/bench_dem_threads_diag.sh [build-dir]
# Environment: ROUNDS [5]  NSTEPS [10000]  WARMUP [2000]  OUTDIR [/tmp/microplast-dem-diag]
#              PEER_BENCH [another microplast-dem-bench timed on 2 threads in every round]
set -euo pipefail
# root, build, bench, packing (BENCH, SHARED)
source "$(dirname "$0")/bench_dem_common.sh" "${1:-}"
ROUNDS=${ROUNDS:-5}; NSTEPS=${NSTEPS:-10000}; WARMUP=${WARMUP:-2000}
OUTDIR=${OUTDIR:-/tmp/microplast-dem-diag}
PEER_BENCH=${PEER_BENCH:-}
mkdir -p "$OUTDIR"
run() {  # tag threads [env...] -> "ns median/stall"
  local tag=$1 t=$2; shift 2
  env "$@" "$bench" "$packing" "$NSTEPS" --threads "$t" --warmup "$WARMUP" --step-times > "$OUTDIR/$tag.log"
  awk '/^ns_per_particle_step=/ {split($0,a,"="); ns=a[2]}
       /^step_times median_ns/ {for (i=1;i<=NF;i++) {split($i,kv,"="); if (kv[1]=="median_ns_per_particle_step") m=kv[2]; if (kv[1]=="stall_excess_fraction") e=kv[2]}}
       /^shares=/ {for (i=1;i<=NF;i++) {split($i,kv,"="); if (kv[1]=="thread0_shares_per_pass") s0=kv[2]; if (kv[1]=="thread0_disk_fraction") f0=kv[2]}}
       END {printf "%.2f %.2f/%.3f", ns, m, e; if (s0 != "" && f0 != 1) printf "/t0:%s/%s", s0, f0}' "$OUTDIR/$tag.log"
}
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR]=$1} END{print v[int((NR+1)/2)]}'; }
echo "diag: $bench, $NSTEPS steps (warm-up $WARMUP), load at start $(cut -d' ' -f1-3 /proc/loadavg), affinity $(taskset -p $$ | awk '{print $NF}')"
declare -A ALL
names="t1 t2 t2_s8 t2_s32 t2_s2 t2_pin"
[ -n "$PEER_BENCH" ] && names="$names peer_t2"
for r in $(seq 1 "$ROUNDS"); do
  load=$(cut -d' ' -f1 /proc/loadavg)
  line="round $r (load $load):"
  for n in $names; do
    case $n in
      t1) v=$(run "t1_r$r" 1) ;;
      t2) v=$(run "t2_r$r" 2) ;;
      t2_pin) v=$(run "t2_pin_r$r" 2 MICROPLAST_DEM_PIN=1) ;;
      t2_s8) v=$(run "t2_s8_r$r" 2 MICROPLAST_DEM_SHARES=8) ;;
      t2_s32) v=$(run "t2_s32_r$r" 2 MICROPLAST_DEM_SHARES=32) ;;
      t2_s2) v=$(run "t2_s2_r$r" 2 MICROPLAST_DEM_SHARES=2) ;;
      peer_t2) PEER_BENCH_RUN=1 v=$(bench=$PEER_BENCH; "$PEER_BENCH" "$packing" "$NSTEPS" --threads 2 --warmup "$WARMUP" > "$OUTDIR/peer_t2_r$r.log"; tail -n 1 "$OUTDIR/peer_t2_r$r.log" | sed 's/^ns_per_particle_step=//') ;;
    esac
    ALL[$n]="${ALL[$n]:-} ${v%% *}"
    line="$line $n=$v"
  done
  echo "$line"
  "$bench" "$packing" "$NSTEPS" --threads 2 --warmup "$WARMUP" --profile > "$OUTDIR/profile_r$r.log"
  echo "round $r profile: $(grep -E '^profile_ns|^profile_thread|^profile_region_overhead|^shares=' "$OUTDIR/profile_r$r.log" | sed 's/profile_thread /t/; s/ (region.*//; s/ (share_counts.*//; s/profile_ns_per_particle_step //; s/ (rebuilds [0-9]*)//' | tr '\n' ' ')"
done
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
t1=$(echo "${ALL[t1]}" | median)
out="median ns per particle-step:"
for n in $names; do m=$(echo "${ALL[$n]}" | median); out="$out $n=$m (speed-up $(awk -v a="$t1" -v b="$m" 'BEGIN{printf "%.2f", a/b}'))"; done
echo "$out"
