#!/usr/bin/env bash
# kappa and n against the time step and the loading rate (issue 7, DEM part; docs/accuracy.md "DEM").
#   docs/dem_studies/dt_rate/run_campaign.sh DEM_BINARY RUN_ROOT [case ...]
# Cases (1500 disks, seed 1, the presets' 16 deg preparation, threads 1):
#   dt0.05  dt0.1  dt0.2   numerics.dt_factor of both runs (isotropic and shear_p50), I = 1e-3
#   I3e-4   I3e-3          inertial_number of the shear stage; the isotropic run is dt0.1's
# (dt0.1 with I = 1e-3 is the base case). Scenarios: docs/dem_studies/dt_rate/scenarios/, made
# from the binary's own presets by make_scenarios.py. Each run writes
# RUN_ROOT/<case>/{isotropic,shear_p50}_1500/ (the layout regenerate_default.sh --dem-dir reads),
# with time.txt (user sys wall) and log.txt, and appends "case,run,cpu_s,wall_s" to
# RUN_ROOT/times.csv. One run at a time under nice -n 10; a finished run is skipped, an
# interrupted one resumes from its checkpoint (--resume).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dem=$1; root=$2; shift 2
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(dt0.1 dt0.05 dt0.2 I3e-3 I3e-4)
mkdir -p "$root"
[ -f "$root/times.csv" ] || echo "case,run,cpu_s,wall_s" > "$root/times.csv"
run() {  # case run scenario
  local case=$1 run=$2 scen=$3 dir="$root/$1/$2_1500"
  if [ -f "$dir/$2.final_packing.txt" ]; then echo "done already: $case $run"; return; fi
  mkdir -p "$dir"
  echo "$(date -u +%H:%M:%S) start $case $run ($scen)"
  /usr/bin/time -f "%U %S %e" -o "$dir/time.txt" nice -n 10 "$dem" --scenario "$scen" \
    --n-particles 1500 --seed 1 --threads 1 --output "$dir" --no-vtu --no-progress --resume > "$dir/log.txt" 2>&1
  read -r u s e < "$dir/time.txt"
  echo "$case,$run,$(echo "$u + $s" | bc),$e" >> "$root/times.csv"
  echo "$(date -u +%H:%M:%S) done $case $run cpu $(echo "$u + $s" | bc) s wall $e s"
}
for c in "${cases[@]}"; do
  case $c in
    dt*) run "$c" isotropic "$here/scenarios/${c}_isotropic.json"
         run "$c" shear_p50 "$here/scenarios/${c}_shear_p50.json" ;;
    I*)  mkdir -p "$root/$c"
         [ -e "$root/$c/isotropic_1500" ] || ln -s ../dt0.1/isotropic_1500 "$root/$c/isotropic_1500"
         run "$c" shear_p50 "$here/scenarios/${c}_shear_p50.json" ;;
    *) echo "unknown case $c" >&2; exit 2 ;;
  esac
done
