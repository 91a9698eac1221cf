#!/bin/bash
# Session 17: each vCPU alone and beside a second busy copy (two processes, pinned): corun.sh ROUNDS BENCH
R=${1:-5}; B=$2; P=/work/shared/bench/packing_5651.txt; N=${STEPS:-8000}
one() { taskset -c $1 $B $P $N --warmup 1500 --threads 1 | tail -1 | sed 's/ns_per_particle_step=//'; }
for r in $(seq 1 $R); do
  a0=$(one 0); a1=$(one 1)
  # both at once: each process's own time
  f0=$(mktemp); f1=$(mktemp)
  (one 0 > $f0) & (one 1 > $f1) & wait
  b0=$(cat $f0); b1=$(cat $f1); rm -f $f0 $f1
  echo "round=$r alone_cpu0=$a0 alone_cpu1=$a1 beside_cpu0=$b0 beside_cpu1=$b1 t=$(date +%H:%M:%S)"
done
