#!/usr/bin/env bash
# Machine ceiling of the 2-thread DEM speed-up, measured beside the 2-thread run itself.
# Per round (all with microplast-dem-bench --step-times):
#   alone        1 thread, unpinned: the same kind of reference as the official ratio of
#                bench_dem_vs_lammps.sh (a 1-thread run on an otherwise idle machine)
#   cpu0 / cpu1  1 thread pinned to CPU 0 / CPU 1 (taskset): the speed of each vCPU alone
#   two_processes  two 1-thread PROCESSES at once (no shared data, no synchronisation):
#                what the two vCPUs give together, t_A and t_B
#   indep        two copies of the specimen in ONE process, one std::thread each
#                (--independent 2, 16-share split per copy, no shared written data)
#   threads2     the same binary on 2 threads
# ceiling = t_alone x (1/t_A + 1/t_B): the throughput of two independent processes in units
# of the alone run (session 8; the sessions 5-7 script printed 2 x t_alone / mean(t_A, t_B));
# ceiling_fast = the same against the fastest 1-thread run of the round (alone, cpu0, cpu1),
# i.e. against a reference on the fast vCPU; speed-up = t_alone / t_threads2;
# fraction = speed-up / ceiling = 1 / (t_threads2 x (1/t_A + 1/t_B)) (the same against any
# reference): the part of what the machine gives that the 2-thread step gets. Each 1-thread
# run is labelled by the vCPU speed its median step shows: fast (< FAST_NS ns per
# particle-step) or slow. Also printed per run: median step / stall excess (share of the wall
# time in steps longer than 2x the median, beyond it) and, on 2 threads, thread 0's shares
# per step and disk fraction. Medians over the rounds at the end.
#
#   scripts/bench_dem_ceiling.sh [build-dir]
# Environment: ROUNDS [3]  NSTEPS [20000]  WARMUP [2000]  OUTDIR [/tmp/microplast-dem-ceiling]
#              BENCH [path of microplast-dem-bench; default <build-dir>/calibration/dem/microplast-dem-bench]
#              FAST_NS [28: vCPU speed label threshold]  PINNED [1: also the cpu0/cpu1 runs]
#              INDEP [1: also the indep run (needs a bench with --independent, session 8)]
set -euo pipefail
# root, build, bench, packing (BENCH, SHARED)
source "$(dirname "$0")/bench_dem_common.sh" "${1:-}"
ROUNDS=${ROUNDS:-3}; NSTEPS=${NSTEPS:-20000}; WARMUP=${WARMUP:-2000}
OUTDIR=${OUTDIR:-/tmp/microplast-dem-ceiling}
FAST_NS=${FAST_NS:-28}; PINNED=${PINNED:-1}; INDEP=${INDEP:-1}
mkdir -p "$OUTDIR"
run() {  # log args... -> ns per particle-step
  local log=$1; shift
  "$bench" "$packing" "$NSTEPS" --warmup "$WARMUP" "$@" > "$OUTDIR/$log.log"
  tail -n 1 "$OUTDIR/$log.log" | sed 's/^ns_per_particle_step=//'
}
stalls() {  # log -> median ns/stall excess[/t0:shares per step/disk fraction of thread 0 (2 threads)]
  awk '/^step_times median_ns/ {for (i=1;i<=NF;i++) {split($i,kv,"="); if (kv[1]=="median_ns_per_particle_step") m=kv[2]; if (kv[1]=="stall_excess_fraction") e=kv[2]}}
       /^shares=/ {for (i=1;i<=NF;i++) {split($i,kv,"="); if (kv[1]=="thread0_shares_per_pass") s0=kv[2]; if (kv[1]=="thread0_disk_fraction") f0=kv[2]}}
       END {printf "%.2f/%.3f", m, e; if (s0 != "" && f0 != 1) printf "/t0:%s/%s", s0, f0}' "$OUTDIR/$1.log"
}
speed() {  # log -> fast|slow from the median step
  awk -v f="$FAST_NS" '/^step_times median_ns/ {for (i=1;i<=NF;i++) {split($i,kv,"="); if (kv[1]=="median_ns_per_particle_step") m=kv[2]}}
       END {print (m < f ? "fast" : "slow")}' "$OUTDIR/$1.log"
}
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR]=$1} END{print v[int((NR+1)/2)]}'; }
echo "ceiling: $bench, $NSTEPS steps (warm-up $WARMUP), load at start $(cut -d' ' -f1-3 /proc/loadavg), fast vCPU: median step < $FAST_NS ns"
A=""; C=""; CF=""; S=""; F=""; FI=""
for r in $(seq 1 "$ROUNDS"); do
  load=$(cut -d' ' -f1 /proc/loadavg)
  alone=$(run "alone_r$r" --threads 1 --step-times)
  fast=$alone; pinned=""
  if [ "$PINNED" = 1 ]; then
    c0=$(taskset -c 0 "$bench" "$packing" "$NSTEPS" --warmup "$WARMUP" --threads 1 --step-times > "$OUTDIR/cpu0_r$r.log"; tail -n 1 "$OUTDIR/cpu0_r$r.log" | sed 's/^ns_per_particle_step=//')
    c1=$(taskset -c 1 "$bench" "$packing" "$NSTEPS" --warmup "$WARMUP" --threads 1 --step-times > "$OUTDIR/cpu1_r$r.log"; tail -n 1 "$OUTDIR/cpu1_r$r.log" | sed 's/^ns_per_particle_step=//')
    fast=$(printf '%s\n' "$alone" "$c0" "$c1" | sort -g | head -n 1)
    pinned=" cpu0=$c0($(speed "cpu0_r$r")) cpu1=$c1($(speed "cpu1_r$r"))"
  fi
  run "pair_a_r$r" --threads 1 --step-times > "$OUTDIR/pair_a_r$r.ns" & pa=$!
  run "pair_b_r$r" --threads 1 --step-times > "$OUTDIR/pair_b_r$r.ns" & pb=$!
  wait "$pa" "$pb"
  a=$(cat "$OUTDIR/pair_a_r$r.ns"); b=$(cat "$OUTDIR/pair_b_r$r.ns")
  indep=""
  if [ "$INDEP" = 1 ]; then
    ip=$(run "indep_r$r" --independent 2 --shares 16)
    ia=$(awk '/^independent/ {for (i=1;i<=NF;i++) {split($i,kv,"="); if (kv[1]=="copy0_ns") a=kv[2]; if (kv[1]=="copy1_ns") b=kv[2]}} END {printf "%.2f/%.2f", a, b}' "$OUTDIR/indep_r$r.log")
    fi_=$(awk -v x="$alone" -v y="$ip" 'BEGIN{printf "%.2f", x / y}')
    indep=" indep=$ia(x$fi_)"
    FI="$FI $fi_"
  fi
  two=$(run "threads2_r$r" --threads 2 --step-times)
  ceil=$(awk -v x="$alone" -v p="$a" -v q="$b" 'BEGIN{printf "%.2f", x * (1/p + 1/q)}')
  ceilf=$(awk -v x="$fast" -v p="$a" -v q="$b" 'BEGIN{printf "%.2f", x * (1/p + 1/q)}')
  sp=$(awk -v x="$alone" -v y="$two" 'BEGIN{printf "%.2f", x / y}')
  fr=$(awk -v y="$two" -v p="$a" -v q="$b" 'BEGIN{printf "%.3f", 1 / (y * (1/p + 1/q))}')
  echo "round $r (load $load): alone=$alone($(speed "alone_r$r"))$pinned two_processes=$a($(speed "pair_a_r$r"))/$b($(speed "pair_b_r$r"))$indep threads2=$two ceiling=$ceil ceiling_fast=$ceilf speedup=$sp speedup_fast=$(awk -v x="$fast" -v y="$two" 'BEGIN{printf "%.2f", x / y}') fraction=$fr"
  echo "round $r median_ns/stall_excess: alone=$(stalls "alone_r$r") two_processes=$(stalls "pair_a_r$r")/$(stalls "pair_b_r$r") threads2=$(stalls "threads2_r$r")"
  A="$A $alone"; C="$C $ceil"; CF="$CF $ceilf"; S="$S $sp"; F="$F $fr"
done
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "median alone_ns=$(echo "$A" | median) ceiling=$(echo "$C" | median) ceiling_fast=$(echo "$CF" | median) thread_speedup_1_to_2=$(echo "$S" | median) fraction_of_ceiling=$(echo "$F" | median)${FI:+ indep_speedup=$(echo "$FI" | median)}"
