#!/bin/bash
# rotated A/B rounds: ab_rot.sh ROUNDS "cfg" BENCH_A BENCH_B ...   (prints round, binary, ns)
R=$1; CFG=$2; shift 2; BS=("$@"); n=${#BS[@]}
P=/work/shared/bench/packing_5651.txt
for r in $(seq 1 $R); do
  for i in $(seq 0 $((n-1))); do
    j=$(( (i + r) % n )); b=${BS[$j]}
    v=$($b $P ${STEPS:-8000} --warmup ${WARMUP:-1500} $CFG 2>&1 | tail -1 | sed 's/ns_per_particle_step=//')
    echo "round=$r bin=$j ns=$v"
  done
done
