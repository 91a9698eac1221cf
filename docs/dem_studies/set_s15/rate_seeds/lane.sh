#!/bin/bash
# one lane: for each seed: preparation to step 1.0M (checkpoint), then the shear_p50 preset at 7e-4 and the same with 1e-3 from it
# usage: B=<microplast-dem of 0bebbda> R=<work dir> lane.sh SEED...   (two lanes ran: seeds 2 3 and 4 5, one per core)
# the 1e-3 scenario: p50_i1e-3.json = `microplast-dem --print-preset shear_p50` with the shear stage's inertial_number 1e-3
B=${B:-/tmp/s15_wp_dem}; R=${R:-/tmp/rate_s15}
O="--n-particles 5651 --no-vtu --no-figures --threads 1 --no-progress"
for s in "$@"; do
  /usr/bin/time -f "%U %S %e" -o $R/prep_s$s.time $B --preset shear_p50 $O --seed $s --output $R/prep_s$s --stop-after-steps 1000000 > $R/prep_s$s.log 2>&1
  cp $R/prep_s$s/shear_p50.checkpoint $R/prep_s${s}_1M.checkpoint
  /usr/bin/time -f "%U %S %e" -o $R/i7_s$s.time $B --preset shear_p50 $O --seed $s --output $R/i7_s$s --start-from $R/prep_s${s}_1M.checkpoint > $R/i7_s$s.log 2>&1
  /usr/bin/time -f "%U %S %e" -o $R/i10_s$s.time $B --scenario $R/p50_i1e-3.json $O --seed $s --output $R/i10_s$s --start-from $R/prep_s${s}_1M.checkpoint > $R/i10_s$s.log 2>&1
  echo "seed $s done $(date +%T)" >> $R/lanes.log
done
