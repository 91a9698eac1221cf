# fe_demo (issue 6): the deal.II host of the UMAT, element test of both models
# on the paper's constant-p path at p0 = 50 kPa, the comparison chart with the
# DEM curves at p ~ 50 kPa found under calibration/data/dem/ (running mean of
# the wall stresses), and the Newton convergence figure of both runs. The
# meshed, shear-band, mesh-study and parallel scenes are separate commands
# (docs/fe_demo.md).
fe="$build/fe_demo/microplast-fe-biaxial"
fe_calib="$calib"
[ -f "$fe_calib" ] || fe_calib="$root/material/data/paper_calibration.json"
# The element runs keep full Newton steps (parameters.prm's line search, for the
# meshed specimen, would pick another of the first shear increment's solutions
# at the tip; the element is the comparison with microplast-point, whose Newton
# takes full steps: docs/fe_demo.md, "Line search").
for fe_model in microstructural modified_cam_clay; do
  stage "fe_element_$fe_model" "$fe" "$root/fe_demo/parameters.prm" \
    --set "Scene/Scene=element" --set "Scene/Path=constant p" --set "Newton/Line search steps=0" \
    --set "Material/Model=$fe_model" --set "Material/Calibration file=$fe_calib" \
    --set "Loading/Shear steps=100" --set "Loading/Axial strain=0.15" \
    --set "Scene/Output directory=$results/fe_demo/element_$fe_model"
done
# DEM curves of the chart: the p = 50 kPa shearing runs the embedded
# calibration was fitted from (the "shear" series of its manifest, read by the
# chart itself), so the models are compared with their own data;
# `chart --dem-dir calibration/data/dem` draws every archived run instead
# (docs/fe_demo.md).
fe_manifest="$root/calibration/data/fits/inputs/manifest.json"
if [ -f "$fe_manifest" ]; then
  fe_chart_dem=(--dem-manifest "$fe_manifest")
else
  fe_chart_dem=(--dem-dir "$root/calibration/data/dem")
fi
stage fe_chart "$fe" chart --out "$results/fe_demo/chart" --p 50e3 \
  "${fe_chart_dem[@]}" --dem-window 0.01 \
  --fe "eq. (10) model, FE=$results/fe_demo/element_microstructural/curve.csv" \
  --fe "modified Cam-clay, FE=$results/fe_demo/element_modified_cam_clay/curve.csv"
stage fe_newton "$fe" newton-chart --out "$results/fe_demo/newton" --steps 4 \
  --run "eq. (10) model, element=$results/fe_demo/element_microstructural/newton.csv" \
  --run "modified Cam-clay, element=$results/fe_demo/element_modified_cam_clay/newton.csv"
