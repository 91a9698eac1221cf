#!/bin/bash
# session 17 prototype (border contacts computed by both shares, XDD=1) against the current step:
# xdd_rounds.sh ROUNDS BENCH  (rotated configurations; 1-thread reference in every round)
R=${1:-8}; B=$2; P=/work/shared/bench/packing_5651.txt
cfgs=("env XDD= $B --threads 1" "env XDD= $B --threads 2" "env XDD=1 $B --threads 2" "env XDD=1 $B --threads 2 --shares 2" "env XDD=1 $B --threads 2 --shares 4" "env XDD= $B --threads 2 --shares 2" "env XDD=1 $B --threads 1 --shares 16")
names=("1t" "2t_S16" "2t_S16_xdd" "2t_S2_xdd" "2t_S4_xdd" "2t_S2" "1t_S16_xdd")
n=${#cfgs[@]}
for r in $(seq 1 $R); do
  for i in $(seq 0 $((n-1))); do
    j=$(( (i + r) % n )); c=${cfgs[$j]}
    set -- $c
    e=$1; shift; x=$1; shift; b=$1; shift
    v=$($e $x $b $P ${STEPS:-10000} --warmup 2000 "$@" 2>&1 | tail -1 | sed 's/ns_per_particle_step=//')
    echo "round=$r cfg=[${names[$j]}] ns=$v t=$(date +%H:%M:%S)"
  done
done
