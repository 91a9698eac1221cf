#!/usr/bin/env bash
# Machine ceiling of the 2-thread DEM speed-up, measured beside the 2-thread run itself:
# per round, microplast-dem-bench on 1 thread alone, then two 1-thread benchmark PROCESSES
# at once (no shared data, no synchronisation: what the two cores give when nothing is
# shared), then the same binary on 2 threads. ceiling = 2 x alone / mean(two at once);
# speed-up = alone / 2 threads. Prints per-round lines and medians. Every run also records
# its step times (microplast-dem-bench --step-times): per run the median step in ns per
# particle-step and the stall excess (share of the wall time spent in steps longer than 2x
# the median, beyond the median) - how much of each result is descheduled-vCPU stalls - and,
# for the 2-thread run, the force shares thread 0 took per step and its fraction of the disks
# (session 7: the threads claim shares at run time, the faster vCPU should take more).
#
#   scripts/bench_dem_ceiling.sh [build-dir]
# Environment: ROUNDS [3]  NSTEPS [20000]  WARMUP [2000]  OUTDIR [/tmp/microplast-dem-ceiling]
#              BENCH [path of microplast-dem-bench; default <build-dir>/calibration/dem/microplast-dem-bench]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build/dem}" && pwd)
bench=${BENCH:-$build/calibration/dem/microplast-dem-bench}
[ -x "$bench" ] || { echo "microplast-dem-bench not found: $bench" >&2; exit 1; }
packing=${SHARED:-/work/shared/bench}/packing_5651.txt
ROUNDS=${ROUNDS:-3}; NSTEPS=${NSTEPS:-20000}; WARMUP=${WARMUP:-2000}
OUTDIR=${OUTDIR:-/tmp/microplast-dem-ceiling}
mkdir -p "$OUTDIR"
run() {  # threads log -> ns per particle-step
  "$bench" "$packing" "$NSTEPS" --threads "$1" --warmup "$WARMUP" --step-times > "$OUTDIR/$2.log"
  tail -n 1 "$OUTDIR/$2.log" | sed 's/^ns_per_particle_step=//'
}
stalls() {  # log -> median ns/stall excess[/t0:shares per step/disk fraction of thread 0 (2 threads)]
  awk '/^step_times median_ns/ {for (i=1;i<=NF;i++) {split($i,kv,"="); if (kv[1]=="median_ns_per_particle_step") m=kv[2]; if (kv[1]=="stall_excess_fraction") e=kv[2]}}
       /^shares=/ {for (i=1;i<=NF;i++) {split($i,kv,"="); if (kv[1]=="thread0_shares_per_pass") s0=kv[2]; if (kv[1]=="thread0_disk_fraction") f0=kv[2]}}
       END {printf "%.2f/%.3f", m, e; if (s0 != "" && f0 != 1) printf "/t0:%s/%s", s0, f0}' "$OUTDIR/$1.log"
}
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR]=$1} END{print v[int((NR+1)/2)]}'; }
echo "ceiling: $bench, $NSTEPS steps (warm-up $WARMUP), load at start $(cut -d' ' -f1-3 /proc/loadavg)"
A=""; C=""; S=""
for r in $(seq 1 "$ROUNDS"); do
  load=$(cut -d' ' -f1 /proc/loadavg)
  alone=$(run 1 "alone_r$r")
  run 1 "pair_a_r$r" > "$OUTDIR/pair_a_r$r.ns" & pa=$!
  run 1 "pair_b_r$r" > "$OUTDIR/pair_b_r$r.ns" & pb=$!
  wait "$pa" "$pb"
  a=$(cat "$OUTDIR/pair_a_r$r.ns"); b=$(cat "$OUTDIR/pair_b_r$r.ns")
  two=$(run 2 "threads2_r$r")
  ceil=$(awk -v x="$alone" -v p="$a" -v q="$b" 'BEGIN{printf "%.2f", 2 * x / (0.5 * (p + q))}')
  sp=$(awk -v x="$alone" -v y="$two" 'BEGIN{printf "%.2f", x / y}')
  echo "round $r (load $load): alone=$alone two_processes=$a/$b threads2=$two ceiling=$ceil speedup=$sp"
  echo "round $r median_ns/stall_excess: alone=$(stalls "alone_r$r") two_processes=$(stalls "pair_a_r$r")/$(stalls "pair_b_r$r") threads2=$(stalls "threads2_r$r")"
  A="$A $alone"; C="$C $ceil"; S="$S $sp"
done
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "median alone_ns=$(echo "$A" | median) ceiling=$(echo "$C" | median) thread_speedup_1_to_2=$(echo "$S" | median)"
