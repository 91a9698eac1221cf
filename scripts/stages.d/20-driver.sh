# shellcheck shell=bash
# Stage 20: material-point driver (microplast-point) on the embedded
# calibration along the DEM's path (constant p = (sigma_1+sigma_3)/2 = 50 kPa,
# plane strain, eps_1 to 15 %), for the microstructural model and modified
# Cam-clay; then, when DEM time series exist, the comparison with RMS errors.
# Sourced by scripts/run_chain.sh ($build, $results, $calib, $root, stage, log).
driver_prog="$build/material/driver/microplast-point"
if [ -f "$calib" ]; then
  driver_calib="$calib"
  log "driver: calibration $driver_calib (embedded DEM calibration)"
else
  driver_calib="$root/material/data/paper_calibration.json"
  log "driver: calibration $driver_calib (hand-written from the paper; the embedded DEM calibration does not exist yet)"
fi
mkdir -p "$results/driver"
for driver_model in microstructural modified_cam_clay; do
  stage "driver-constant-p-$driver_model" "$driver_prog" preset constant_p \
    --parameters "$driver_calib" --model "$driver_model" --p0 50e3 --eps-max 0.15 -n 300 -q \
    --out "$results/driver/constant_p50_$driver_model.csv"
done
stage "driver-drained-triaxial-mcc-example" "$driver_prog" preset drained_triaxial \
  --parameters "$root/material/data/mcc_example.json" -q \
  --out "$results/driver/drained_triaxial_mcc_example.csv"

# DEM comparison: the constant-p shearing time series of the DEM, if any.
driver_dem=""
# First choice: the series the embedded calibration was compared with (5651 disks,
# running mean over +-0.25 % of eps_1, written by microplast-calibrate), so the RMS
# printed here is the one in docs/calibration.md.
for f in "$root"/calibration/data/fits/dem_shear_0_running_mean.timeseries.csv "$root"/calibration/data/dem/*shear_p50*timeseries.csv "$root"/calibration/data/fits/inputs/*shear_p50*timeseries.csv "$results"/dem/*shear_p50*timeseries.csv; do
  if [ -f "$f" ]; then driver_dem="$f"; break; fi
done
if [ -n "$driver_dem" ]; then
  log "driver: DEM time series $driver_dem"
  stage "driver-compare-dem" "$driver_prog" compare --parameters "$driver_calib" \
    --dem "$driver_dem" -q --out-dir "$results/driver/compare_dem"
  if [ -f "$results/driver/compare_dem/compare_rms.csv" ]; then
    log "driver: RMS against DEM (model_id 0 = microstructural, 1 = modified_cam_clay):"
    while read -r driver_line; do log "  $driver_line"; done < <(grep -v '^#' "$results/driver/compare_dem/compare_rms.csv")
  fi
else
  log "[not available] driver-compare-dem: no DEM constant-p time series (calibration/data/dem/ or calibration/data/fits/inputs/*shear_p50*timeseries.csv) yet"
fi
