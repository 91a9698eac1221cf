#!/usr/bin/env bash
# FE part of the speed-vs-accuracy study (issue 7): the meshed biaxial scene
# (meshed_biaxial.prm) per integrator (implicit; explicit substepping at STOL
# 1e-4 and 1e-6; forward Euler) at 10, 20, 50, 100 shear steps, against an
# implicit 200-step reference. Writes OUT/fe_specimen_steps.{csv,png,gp}
# (global Newton iterations, step cuts, wall time, final and max error of
# sigma_1/sigma_3) and OUT/fe_runs/ (every run's fe_demo output and log).
#
#   material/accuracy/fe_scenes/run_meshed.sh [OUT] [BUILD_ACCURACY] [FE_PROGRAM]
#
# Defaults: OUT = build/accuracy/fe_meshed, the accuracy build build/accuracy,
# FE program build/fe/fe_demo/microplast-fe-biaxial (a deal.II build). Each
# run is limited to TIMEOUT seconds (default 30): a run that stalls counts as
# not completed. Runs under nice -n 10 (shared machine).
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
out=${1:-build/accuracy/fe_meshed}
acc=${2:-build/accuracy}/material/accuracy/microplast-accuracy
fe=${3:-build/fe/fe_demo/microplast-fe-biaxial}
cd "$root"
for f in "$acc" "$fe"; do
  [ -x "$f" ] || { echo "run_meshed.sh: $f not built" >&2; exit 2; }
done
exec nice -n 10 "$acc" fe --scene specimen --prm material/accuracy/fe_scenes/meshed_biaxial.prm \
  --program "$fe" --steps 10 20 50 100 --stols 1e-4 1e-6 --reference-steps 200 \
  --timeout "${TIMEOUT:-30}" --out "$out"
