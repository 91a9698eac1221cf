# DEM demo (issue 3): 300 disks, preparation at 5 kPa, isotropic 50 kPa, constant-p shearing
# to eps1 = 4 % (time series, contact snapshots, force chains, Fig. 3 picture). ~10-30 s.
stage dem-demo "$build/calibration/dem/microplast-dem" --preset demo --output "$results/dem_demo" --no-vtu --no-progress
