# Stage of issue 4 (sourced by scripts/run_chain.sh): no DEM run here. Redraws
# every analysis figure (Figs. 2, 3, 6-10, 12-14) from the CSV data the
# embedded calibration was fitted from (calibration/data/fits/, seconds), and
# validates the embedded calibration file and copies it into $results.
# Regenerating the embedded default itself (DEM runs + fits) is documented in
# docs/calibration.md; it is not part of ./run.sh.
calibrate="$build/calibration/analysis/microplast-calibrate"
if [ -d "$root/calibration/data/fits" ]; then
  stage calibration-figures "$calibrate" figures \
    --fits "$root/calibration/data/fits" --out "$results/calibration/figures"
else
  log "[not available] calibration-figures: calibration/data/fits/ does not exist yet"
fi
if [ -f "$calib" ]; then
  stage calibration-validate "$calibrate" validate "$calib" \
    --copy-to "$results/calibration/calibration.json"
fi
