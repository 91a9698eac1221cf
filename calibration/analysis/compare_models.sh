#!/usr/bin/env bash
# Runs the material-point driver (microplast-point compare, material/driver)
# with a calibration and its variants along the constant-p path of every DEM
# shear run of the fit, against the DEM curve as a running mean of the wall
# stresses over +-0.25 % of eps_1 (fits/dem_shear_<k>_running_mean.timeseries.csv,
# written by microplast-calibrate run), and collects the RMS errors.
#
#   calibration/analysis/compare_models.sh --build DIR --fit OUT [--out DIR] [--figures DIR]
#
# OUT is the --out folder of `microplast-calibrate run` (calibration.json,
# variants/*.json, fits/). Writes DIR/compare_rms_all.csv (variant, run, p,
# model, rms_stress_ratio, rms_eps_v, points) and, per variant and run, the
# driver's compare_dem.png and CSVs; with --figures, copies the PNGs and the
# model/DEM CSVs there as compare_<variant>_<run>.{png,csv}.
set -euo pipefail
build=""
fit=""
out=""
figs=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --fit) fit=$(cd "$2" && pwd); shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --figures) figs="$2"; shift 2 ;;
    *) echo "unknown option $1 (options: --build DIR --fit OUT --out DIR --figures DIR)" >&2; exit 2 ;;
  esac
done
[ -n "$build" ] && [ -n "$fit" ] || { echo "usage: $0 --build DIR --fit OUT [--out DIR] [--figures DIR]" >&2; exit 2; }
point="$build/material/driver/microplast-point"
[ -x "$point" ] || { echo "missing $point (build the target microplast-point)" >&2; exit 1; }
[ -f "$fit/calibration.json" ] || { echo "missing $fit/calibration.json" >&2; exit 2; }
out="${out:-$fit/compare}"
mkdir -p "$out"
tmp="$out/compare_rms_all.csv.tmp"
echo "variant,run,p,model,rms_stress_ratio,rms_eps_v,points" > "$tmp"
variants=("default=$fit/calibration.json")
for v in "$fit"/variants/*.json; do [ -f "$v" ] && variants+=("$(basename "$v" .json)=$v"); done
for vv in "${variants[@]}"; do
  name="${vv%%=*}"; file="${vv#*=}"
  for dem in "$fit"/fits/dem_shear_*_running_mean.timeseries.csv; do
    [ -f "$dem" ] || continue
    run=$(basename "$dem" | sed 's/dem_shear_\([0-9]*\)_.*/\1/')
    d="$out/$name/run$run"
    mkdir -p "$d"
    "$point" compare -f "$file" --dem "$dem" -q -d "$d" > "$d/log.txt" 2>&1 || echo "warning: $name run $run: microplast-point exited $? (see $d/log.txt)" >&2
    p=$(grep -m1 'p0 = median p' "$d/log.txt" | sed 's/.*median p = \([0-9.e+]*\) Pa.*/\1/' || true)
    [ -f "$d/compare_rms.csv" ] || continue
    m0=$(grep '^# model_0' "$d/compare_rms.csv" | sed 's/.*: *//'); m1=$(grep '^# model_1' "$d/compare_rms.csv" | sed 's/.*: *//')
    grep -v '^#' "$d/compare_rms.csv" | tail -n +2 | while IFS=, read -r id rr re np; do
      mn="$m0"; [ "$id" = 1 ] && mn="$m1"
      echo "$name,$run,${p:-0},$mn,$rr,$re,$np" >> "$tmp"
    done
    if [ -n "$figs" ]; then
      mkdir -p "$figs"
      cp "$d/compare_dem.png" "$figs/compare_${name}_run${run}.png"
      for c in "$d"/compare_*.csv; do
        b=$(basename "$c" .csv); b=${b#compare_}
        [ "$b" = dem_input ] && [ "$name" != default ] && continue
        cp "$c" "$figs/compare_${name}_run${run}_${b}.csv"
      done
    fi
  done
done
mv "$tmp" "$out/compare_rms_all.csv"
column -s, -t "$out/compare_rms_all.csv"
