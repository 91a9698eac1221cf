#!/usr/bin/env bash
# Evidence for docs/accuracy/fe_meshed.md: why the meshed biaxial scene
# (meshed_biaxial.prm, 4 x 6 Q2; and 8 x 12 with 400 steps) stops at the first
# shear increment. Each run records every UMAT call of the first attempts of
# that increment (fe_demo Debug/UMAT call log) and the Newton details per
# iteration; the calls are then replayed outside the FE host with a
# central-difference check of DDSDDE and the elastic/plastic count per
# iteration (microplast-fe-umat-replay --fd, --active-set).
#
#   material/accuracy/fe_scenes/diagnose_first_shear.sh [OUT] [BUILD_FE]
#
# Defaults: OUT = build/fe_first_shear, BUILD_FE = build/fe (a deal.II
# build with microplast-fe-biaxial, microplast-fe-umat-replay and the UMAT).
# Runs under nice -n 10, one after the other; about 3 min CPU in all (the
# explicit isotropic stage at the vertex is most of it). Every run stops by
# itself after 7 cuts (Loading/Maximum step cuts), failing safely.
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
cd "$root"
out=${1:-build/fe_first_shear}
build=${2:-build/fe}
fe=$build/fe_demo/microplast-fe-biaxial
replay=$build/fe_demo/microplast-fe-umat-replay
for f in "$fe" "$replay"; do
  [ -x "$f" ] || { echo "diagnose_first_shear.sh: $f not built" >&2; exit 2; }
done
mkdir -p "$out"
# material/data/paper_calibration.json in the model's parameter-table order
# (as microplast-accuracy fe builds PROPS), eta_fade 1e-3; tail: integrator,
# yield tolerance, STOL, max iterations, OCR, e0.
props="0.813, 0.6, 3.6, 50000, 0.0135, 2.14, 31700000, 0.5, 0.2, 7.1, 1, 1, 0, 0.001"
run() {
  local name=$1; shift
  echo "== $name"
  nice -n 10 stdbuf -oL "$fe" material/accuracy/fe_scenes/meshed_biaxial.prm \
    --set "Scene/Output directory=$out/$name" --set "Output/PNG=false" --set "Output/VTU every=0" \
    --set "Refinement/Cycles=0" --set "Material/State variables=8" --set "Loading/Maximum step cuts=7" \
    --set "Debug/UMAT call log=calls.csv" "$@" > "$out/$name.log" 2>&1 || true
  grep -v "Newton iterations, 0 cuts" "$out/$name.log" | tail -12
}
# 1. explicit STOL 1e-6 (residual tolerance = STOL, as the accuracy study), 100 shear steps
run explicit_stol1e-6_100steps --set "Loading/Shear steps=100" --set "Newton/Residual tolerance=1e-6" \
  --set "Material/Properties=$props, 1, 1e-10, 1e-6, 50, 1, 0.2685" --set "Debug/Attempts=8"
# 2. the same with the host's perturbation tangent in shearing, then with a line search
run explicit_perturbation_100steps --set "Loading/Shear steps=100" --set "Newton/Residual tolerance=1e-6" \
  --set "Material/Properties=$props, 1, 1e-10, 1e-6, 50, 1, 0.2685" --set "Debug/Attempts=2" \
  --set "Newton/Tangent=perturbation" --set "Newton/Perturbation from time=1"
run explicit_perturbation_linesearch4_100steps --set "Loading/Shear steps=100" --set "Newton/Residual tolerance=1e-6" \
  --set "Material/Properties=$props, 1, 1e-10, 1e-6, 50, 1, 0.2685" --set "Debug/Attempts=2" \
  --set "Newton/Tangent=perturbation" --set "Newton/Perturbation from time=1" --set "Newton/Line search steps=4"
# 3. implicit on 8 x 12 cells with 400 shear steps (the finer reference that fails)
run implicit_8x12_400steps --set "Loading/Shear steps=400" --set "Geometry/Cells in x=8" --set "Geometry/Cells in y=12" \
  --set "Material/Properties=$props, 0, 1e-10, 1e-6, 50, 1, 0.2685" --set "Debug/Attempts=12"
# 4. implicit 4 x 6, 100 steps (completes): calls of one mid-shear increment (t = 1.5)
run implicit_100steps_mid_shear --set "Loading/Shear steps=100" \
  --set "Material/Properties=$props, 0, 1e-10, 1e-6, 50, 1, 0.2685" --set "Debug/Attempts=1" --set "Debug/From time=1.5"

echo "== replays (tangent check: central differences of the UMAT's own update, steps 1e-9, 1e-8, 1e-7)"
e=$out/explicit_stol1e-6_100steps/calls.csv
m=$out/implicit_100steps_mid_shear/calls.csv
for it in 0 3 6; do
  echo "-- explicit, first attempt (dt = 0.01 of a step), Newton iteration $it"
  nice -n 10 "$replay" --calls "$e" --attempt 0 --iteration "$it" --fd 1e-9 | tail -1
done
echo "-- implicit, mid-shear increment, iteration 1"
nice -n 10 "$replay" --calls "$m" --iteration 1 --fd 1e-9 | tail -1
echo "-- the same inputs through explicit substepping (PROPS(15) = 1, STOL 1e-8)"
nice -n 10 "$replay" --calls "$m" --iteration 1 --fd 1e-9 --prop 15=1 --prop 17=1e-8 | tail -1
echo "-- explicit, 8th attempt (dt = 1e-5 of a step), iteration 2: per-call CSV"
nice -n 10 "$replay" --calls "$e" --attempt 7 --iteration 2 --fd 1e-9 --out "$out/replay_explicit_attempt7_iteration2.csv" | tail -2
echo "== elastic/plastic points per Newton iteration and flips between iterations"
nice -n 10 "$replay" --calls "$e" --active-set --out "$out/active_set_explicit.csv" | tail -9
nice -n 10 "$replay" --calls "$out/implicit_8x12_400steps/calls.csv" --active-set --out "$out/active_set_implicit_8x12.csv" | tail -13
