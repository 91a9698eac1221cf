#!/usr/bin/env bash
# Session 8: separates the causes of the 2-thread DEM step's loss against two independent
# processes (docs/dem_speed.md, session 8, experiment (a)). Interleaved rounds on the
# benchmark packing, each round (wall ns per particle-step; for the pairs the throughput in
# the units of one run, 1 / (1/t_A + 1/t_B)):
#   t1        1 thread alone (the reference)
#   procs     two 1-thread processes at once (nothing shared)                 -> A/B and pair
#   procs16   two 1-thread processes at once, each with the 16-share split     -> pair
#   indep     two copies of the specimen in ONE process, one std::thread each
#             (microplast-dem-bench --independent 2: no shared written data)   -> A/B and pair
#   indep16   the same, each copy with the 16-share split (--shares 16)         -> pair
#   t2        the 2-thread step (16 shares claimed at run time)
#   (also accepted in RUNS: t2_sN = 2 threads with N shares, indep_sN = indep with N shares,
#    t2_pin = 2 threads pinned, MICROPLAST_DEM_PIN=1, t2_blocks / t2_inter = 2 threads with
#    the static contiguous / interleaved share assignment, --assignment; peer_t1, peer_t2,
#    peer_t2_inter = the same with PEER_BENCH, another microplast-dem-bench)
# indep = procs: threads of one process cost nothing by themselves; indep16 = t2: the loss of
# the 2-thread step is not the data its threads share; indep16 = procs16 and t2 slower: it is.
#
#   scripts/bench_dem_threads_sharing.sh [build-dir]
# Environment: ROUNDS [5]  NSTEPS [10000]  WARMUP [2000]  OUTDIR [/tmp/microplast-dem-sharing]
#              BENCH [microplast-dem-bench; default <build-dir>/calibration/dem/microplast-dem-bench]
#              RUNS [t1 procs procs16 indep indep16 t2: which runs, in this order]
#              PEER_BENCH [another microplast-dem-bench for the peer_* runs]
set -euo pipefail
# root, build, bench, packing (BENCH, SHARED)
source "$(dirname "$0")/bench_dem_common.sh" "${1:-}"
ROUNDS=${ROUNDS:-5}; NSTEPS=${NSTEPS:-10000}; WARMUP=${WARMUP:-2000}
OUTDIR=${OUTDIR:-/tmp/microplast-dem-sharing}
RUNS=${RUNS:-t1 procs procs16 indep indep16 t2}
PEER_BENCH=${PEER_BENCH:-}
mkdir -p "$OUTDIR"
one() {  # log args... -> ns
  local log=$1; shift
  "$bench" "$packing" "$NSTEPS" --warmup "$WARMUP" "$@" > "$OUTDIR/$log.log"
  tail -n 1 "$OUTDIR/$log.log" | sed 's/^ns_per_particle_step=//'
}
pair() {  # tag args... -> "A/B pair" (two processes started together)
  local tag=$1; shift
  one "${tag}_a" "$@" > "$OUTDIR/${tag}_a.ns" & local pa=$!
  one "${tag}_b" "$@" > "$OUTDIR/${tag}_b.ns" & local pb=$!
  wait "$pa" "$pb"
  awk -v a="$(cat "$OUTDIR/${tag}_a.ns")" -v b="$(cat "$OUTDIR/${tag}_b.ns")" 'BEGIN{printf "%.2f/%.2f %.3f", a, b, 1/(1/a+1/b)}'
}
indep() {  # tag args... -> "A/B pair" (two copies in one process)
  local tag=$1; shift
  local ns; ns=$(one "$tag" --independent 2 "$@")
  awk -v p="$ns" '/^independent/ {for (i=1;i<=NF;i++) {split($i,kv,"="); if (kv[1]=="copy0_ns") a=kv[2]; if (kv[1]=="copy1_ns") b=kv[2]}}
                  END {printf "%.2f/%.2f %.3f", a, b, p}' "$OUTDIR/$tag.log"
}
median() { tr ' ' '\n' | { grep -v '^$' || true; } | sort -g | awk '{v[NR]=$1} END{print v[int((NR+1)/2)]}'; }
echo "sharing: $bench, $NSTEPS steps (warm-up $WARMUP), load at start $(cut -d' ' -f1-3 /proc/loadavg)"
declare -A ALL
for r in $(seq 1 "$ROUNDS"); do
  line="round $r (load $(cut -d' ' -f1 /proc/loadavg)):"
  for n in $RUNS; do
    case $n in
      t1) v=$(one "t1_r$r" --threads 1); v="$v $v" ;;
      t2) v=$(one "t2_r$r" --threads 2); v="$v $v" ;;
      procs) v=$(pair "procs_r$r" --threads 1) ;;
      procs16) v=$(pair "procs16_r$r" --threads 1 --shares 16) ;;
      indep) v=$(indep "indep_r$r") ;;
      indep16) v=$(indep "indep16_r$r" --shares 16) ;;
      indep_s*) v=$(indep "${n}_r$r" --shares "${n#indep_s}") ;;
      t2_s*) v=$(one "${n}_r$r" --threads 2 --shares "${n#t2_s}"); v="$v $v" ;;
      t2_pin) v=$(MICROPLAST_DEM_PIN=1 one "${n}_r$r" --threads 2); v="$v $v" ;;
      t2_blocks) v=$(one "${n}_r$r" --threads 2 --assignment static_blocks); v="$v $v" ;;
      peer_t2) v=$(bench=$PEER_BENCH one "${n}_r$r" --threads 2); v="$v $v" ;;
      peer_t2_inter) v=$(bench=$PEER_BENCH one "${n}_r$r" --threads 2 --assignment static_interleaved); v="$v $v" ;;
      peer_t1) v=$(bench=$PEER_BENCH one "${n}_r$r" --threads 1); v="$v $v" ;;
      t2_inter) v=$(one "${n}_r$r" --threads 2 --assignment static_interleaved); v="$v $v" ;;
      *) echo "unknown run $n" >&2; exit 1 ;;
    esac
    ALL[$n]="${ALL[$n]:-} ${v##* }"
    case $n in t1|t2|t2_*|peer_*) line="$line $n=${v##* }" ;; *) line="$line $n=${v% *}:${v##* }" ;; esac
  done
  echo "$line"
done
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
t1=$(echo "${ALL[t1]:-}" | median)
out="median ns per particle-step (pairs: throughput in the units of one run):"
for n in $RUNS; do
  m=$(echo "${ALL[$n]:-}" | median)
  if [ -z "$m" ]; then out="$out $n=n/a"; continue; fi  # (e.g. a peer without the option)
  out="$out $n=$m"; [ -n "$t1" ] && out="$out (x$(awk -v a="$t1" -v b="$m" 'BEGIN{printf "%.2f", a/b}'))"
done
echo "$out"
