#!/bin/bash
# Session 17: rotated rounds of the 1- and 2-thread step against K = 2 independent copies,
# free-running and in lockstep (a barrier after every step). Usage: lockstep.sh ROUNDS BENCH
R=${1:-8}; B=${2:-/work/main/build/dem/calibration/dem/microplast-dem-bench}
P=/work/shared/bench/packing_5651.txt
cfgs=("--threads 1" "--threads 2" "--threads 2 --shares 2" "--threads 2 --shares 4" "--independent 2 --lockstep --shares 2" "--independent 2 --lockstep")
n=${#cfgs[@]}
for r in $(seq 1 $R); do
  for i in $(seq 0 $((n-1))); do
    c=${cfgs[$(( (i + r) % n ))]}
    out=$($B $P 10000 --warmup 2000 $c 2>&1)
    v=$(echo "$out" | tail -1 | sed 's/ns_per_particle_step=//')
    extra=$(echo "$out" | grep -o "copy[01]_ns=[0-9.]*" | tr '\n' ' ')
    echo "round=$r cfg=[$c] ns=$v $extra load=$(cut -d' ' -f1 /proc/loadavg) t=$(date +%H:%M:%S)"
  done
done
