#!/bin/bash
# copies the session-15/16 seed runs at 7e-4 into calibration/data/dem (what the pipeline reads)
set -e
D=/work/main/calibration/data/dem
keep() {  # keep SRC DST KPA
  mkdir -p $2
  cp $1/shear_p$3.timeseries.csv $1/shear_p$3.elgp.csv $2/
  for f in $1/shear_p$3_shear_*.contacts.csv; do case $f in *_shear_end.contacts.csv) ;; *) cp $f $2/ ;; esac; done
}
for s in 2 3 4 5; do
  keep /tmp/rate_s15/i7_s$s $D/shear_p50_5651_s15_seed$s 50
  cp /tmp/rate_s15/i7_s$s.time $D/shear_p50_5651_s15_seed$s/time.txt
  echo "microplast-dem-af015e1-dirty (= 0bebbda: af015e1 + the session-15 preset change, shear_stage inertial_number 1e-3 -> 7e-4, the only change in the tree when it was built)" > $D/shear_p50_5651_s15_seed$s/commit.txt
  for p in 100 200; do
    keep /tmp/pool_s16/p${p}_s$s $D/shear_p${p}_5651_s16_seed$s $p
    cp /tmp/pool_s16/p${p}_s$s.time $D/shear_p${p}_5651_s16_seed$s/time.txt
    echo "microplast-dem-e38979f (build/dem, Release, -DMICROPLAST_WERROR=ON; the DEM code of a1ee8d0/5dd504b: 1-thread arithmetic bit for bit 0bebbda's, bench state_checksum 97995ed65644e49d)" > $D/shear_p${p}_5651_s16_seed$s/commit.txt
  done
done
