#!/bin/bash
# one lane of the session-16 pooled set: for each seed, shear_p100 and shear_p200 (presets at 7e-4) at 5651 disks,
# 1 thread, from that seed's preparation checkpoint at step 1.0M (session 15 rate_seeds lane.sh: --preset shear_p50 --stop-after-steps 1000000)
# usage: B=<microplast-dem> R=<work dir> pool_lane.sh SEED...
B=${B:-/tmp/s16_dem}; R=${R:-/tmp/pool_s16}; C=${C:-/tmp/rate_s15}
O="--n-particles 5651 --no-vtu --no-figures --threads 1 --no-progress"
for s in "$@"; do
  for p in 100 200; do
    /usr/bin/time -f "%U %S %e" -o $R/p${p}_s$s.time $B --preset shear_p$p $O --seed $s --output $R/p${p}_s$s --start-from $C/prep_s${s}_1M.checkpoint > $R/p${p}_s$s.log 2>&1
    echo "seed $s p$p rc=$? $(date +%T)" >> $R/lanes.log
  done
done
