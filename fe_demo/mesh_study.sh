#!/usr/bin/env bash
# Mesh dependence of the post-peak shear band (issue 6): the scene
# fe_demo/shear_band.prm on three uniform meshes (8 x 12, 16 x 24, 32 x 48 Q2
# cells, no adaptivity) and on the adaptive mesh (8 x 12 refined three times
# where the plastic strain localizes). Writes into OUT:
#   uniform_<nx>x<ny>/, adaptive/   the runs (curve.csv, summary.csv, band*.png, VTU, log.txt)
#   mesh_study.csv                  one summary row per run (columns of summary.csv + the run name)
#   curves/chart.png + chart_*.csv  sigma_1/sigma_3 and eps_v against eps_1 of all runs
#
#   fe_demo/mesh_study.sh build/fe/fe_demo/microplast-fe-biaxial OUT [extra --set arguments...]
#
# About 5-10 minutes on a loaded 2-core machine (the 32 x 48 run dominates);
# run it under nice.
set -euo pipefail
fe=${1:?usage: mesh_study.sh path/to/microplast-fe-biaxial OUT [--set ...]}
out=${2:?usage: mesh_study.sh path/to/microplast-fe-biaxial OUT [--set ...]}
shift 2
extra=("$@")
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
runs=()
run() {
  local name=$1
  shift
  echo "== $name"
  local t0=$SECONDS
  "$fe" "$here/shear_band.prm" --set "Scene/Output directory=$out/$name" "$@" > "$out/$name.log" 2>&1 ||
    { echo "   FAILED (see $out/$name.log)"; tail -3 "$out/$name.log"; }
  mv "$out/$name.log" "$out/$name/log.txt" 2> /dev/null || true
  echo "   $((SECONDS - t0)) s; $(grep -c 'abandoned' "$out/$name/log.txt" 2> /dev/null || echo 0) increments cut"
  runs+=("$name")
}
for mesh in "8 12" "16 24" "32 48"; do
  set -- $mesh
  nx=$1 ny=$2
  shift 2
  run "uniform_${nx}x${ny}" --set "Geometry/Cells in x=$nx" --set "Geometry/Cells in y=$ny" --set "Refinement/Cycles=0" \
    --set "Output/VTU every=0" "${extra[@]+"${extra[@]}"}"
done
run adaptive "${extra[@]+"${extra[@]}"}"

# One table of the summaries, and the curves in one chart.
tmp=$(mktemp "$out/.mesh_study.XXXXXX")
trap 'rm -f "$tmp"' EXIT  # (an aborted run leaves no temporary; after the mv there is nothing to remove)
first=1
for name in "${runs[@]}"; do
  s="$out/$name/summary.csv"
  [ -f "$s" ] || continue
  if [ $first = 1 ]; then
    echo "# what: mesh study of fe_demo/shear_band.prm (fe_demo/mesh_study.sh); columns as summary.csv of each run" > "$tmp"
    echo "run,$(grep -v '^#' "$s" | head -1)" >> "$tmp"
    first=0
  fi
  echo "$name,$(grep -v '^#' "$s" | sed -n 2p)" >> "$tmp"
done
mv "$tmp" "$out/mesh_study.csv"
chmod 644 "$out/mesh_study.csv"
chart_args=()
for name in "${runs[@]}"; do
  [ -f "$out/$name/curve.csv" ] && chart_args+=(--fe "${name//_/ }=$out/$name/curve.csv")
done
"$fe" chart --out "$out/curves" --p 50e3 "${chart_args[@]}"
echo "wrote $out/mesh_study.csv"
