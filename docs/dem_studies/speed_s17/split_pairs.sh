#!/bin/bash
# paired S=1 / S=2 (or $S2) runs of each binary on one pinned CPU, rotated: split_pairs.sh ROUNDS CPU BIN...
R=$1; CPU=$2; shift 2; BS=("$@"); n=${#BS[@]}; P=/work/shared/bench/packing_5651.txt
for r in $(seq 1 $R); do
  for i in $(seq 0 $((n-1))); do
    j=$(( (i + r) % n )); b=${BS[$j]}
    for s in 1 ${S2:-2}; do
      o=$(taskset -c $CPU $b $P ${STEPS:-5000} --warmup 1000 --threads 1 --shares $s --profile 2>&1)
      echo "round=$r bin=$j S=$s $(echo "$o" | grep profile_ns | sed 's/profile_ns_per_particle_step//; s/(rebuilds 1)//') $(echo "$o" | tail -1)"
    done
  done
done
