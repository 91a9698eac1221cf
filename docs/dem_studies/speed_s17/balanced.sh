#!/bin/bash
# Session 17: the 2-thread step against the two vCPUs measured alone in the same round:
# balanced.sh ROUNDS BENCH_HEAD BENCH_PROTOTYPE   (prototype: XDD=1, XSPLIT = share 0's fraction at S = 2)
R=${1:-5}; B=$2; X=$3; P=/work/shared/bench/packing_5651.txt; N=${STEPS:-8000}
ns() { "$@" 2>&1 | tail -1 | sed 's/ns_per_particle_step=//'; }
for r in $(seq 1 $R); do
  a0=$(ns taskset -c 0 $B $P $N --warmup 1500 --threads 1)
  a1=$(ns taskset -c 1 $B $P $N --warmup 1500 --threads 1)
  d=$(ns $B $P $N --warmup 1500 --threads 2)
  dp=$(ns env MICROPLAST_DEM_PIN=1 $B $P $N --warmup 1500 --threads 2)
  x50=$(ns env XDD=1 XSPLIT=0.50 MICROPLAST_DEM_PIN=1 $X $P $N --warmup 1500 --threads 2 --shares 2)
  x55=$(ns env XDD=1 XSPLIT=0.55 MICROPLAST_DEM_PIN=1 $X $P $N --warmup 1500 --threads 2 --shares 2)
  echo "round=$r alone_cpu0=$a0 alone_cpu1=$a1 default=$d default_pinned=$dp xdd_s2_050=$x50 xdd_s2_055=$x55 t=$(date +%H:%M:%S)"
done
