#!/usr/bin/env bash
# kappa and n against the time step and the loading rate (issue 7, DEM part; docs/accuracy.md "DEM").
#   docs/dem_studies/dt_rate/run_campaign.sh DEM_BINARY RUN_ROOT [case ...]
# Cases (1500 disks, seed 1, the presets' 16 deg preparation, threads 1):
#   dt0.05  dt0.1  dt0.2   numerics.dt_factor of both runs (isotropic and shear_p50), I = 1e-3
#   I3e-4   I3e-3          inertial_number of the shear stage; the isotropic run is dt0.1's
#   pk_dt0.05 pk_dt0.1 pk_dt0.2   the same dt_factors on one specimen: the isotropic run from the
#                          end of dt0.1's 5 kPa hold, the shear run from the end of its 50 kPa
#                          hold (packings: positions only, re-settled at the hold's pressure)
#   s<k>_pk_dt0.05 ...     the one-specimen isotropic runs for seed k (eq. 7 only): from the end of
#                          the 5 kPa hold of RUN_ROOT/s<k>_dt0.1/isotropic_1500 (a seed-k isotropic
#                          run at 0.1 dt_c made beforehand); the shear run is s<k>_dt0.1's own
# (dt0.1 with I = 1e-3 is the base case). Scenarios: docs/dem_studies/dt_rate/scenarios/, made
# from the binary's own presets by make_scenarios.py (SCENARIOS=DIR takes them from DIR instead,
# e.g. docs/dem_studies/dt_rate_s7/scenarios of session 7). Each run writes
# RUN_ROOT/<case>/{isotropic,shear_p50}_1500/ (the layout regenerate_default.sh --dem-dir reads),
# with time.txt (user sys wall) and log.txt, and appends "case,run,cpu_s,wall_s" to
# RUN_ROOT/times.csv. One run at a time under nice -n 10; a finished run is skipped, an
# interrupted one resumes from its checkpoint (--resume).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dem=$1; root=$2; shift 2
cases=("$@")
scen_dir=${SCENARIOS:-$here/scenarios}
[ ${#cases[@]} -gt 0 ] || cases=(dt0.1 dt0.05 dt0.2 I3e-3 I3e-4)
mkdir -p "$root"
[ -f "$root/times.csv" ] || echo "case,run,cpu_s,wall_s" > "$root/times.csv"
run() {  # case run scenario [packing]
  local case=$1 run=$2 scen=$3 dir="$root/$1/$2_1500" pk=()
  [ $# -gt 3 ] && pk=(--packing "$4")
  if [ -f "$dir/$2.final_packing.txt" ]; then echo "done already: $case $run"; return; fi
  mkdir -p "$dir"
  echo "$(date -u +%H:%M:%S) start $case $run ($scen)"
  /usr/bin/time -f "%U %S %e" -o "$dir/time.txt" nice -n 10 "$dem" --scenario "$scen" \
    "${pk[@]}" --n-particles 1500 --seed 1 --threads 1 --output "$dir" --no-vtu --no-progress --resume > "$dir/log.txt" 2>&1
  read -r u s e < "$dir/time.txt"
  echo "$case,$run,$(echo "$u + $s" | bc),$e" >> "$root/times.csv"
  echo "$(date -u +%H:%M:%S) done $case $run cpu $(echo "$u + $s" | bc) s wall $e s"
}
packing() {  # particles.csv of a hold -> packing file (x y r; box and boundary from its header)
  python3 - "$1" "$2" <<'PY'
import sys
src, dst = sys.argv[1:]
head, rows = {}, []
for l in open(src):
    if l.startswith("#"):
        k, _, v = l[1:].partition(":")
        head[k.strip()] = v.strip()
    elif not l.startswith("id"):
        c = l.split(",")
        rows.append(f"{c[1]} {c[2]} {c[3]}")
with open(dst + ".tmp", "w") as f:
    f.write(f"# packing of {src} (positions only: no velocities, no contact history)\n")
    f.write(f"# box {head['box']}\n# boundary {head['boundary']}\n" + "\n".join(rows) + "\n")
import os; os.replace(dst + ".tmp", dst)
PY
}
for c in "${cases[@]}"; do
  case $c in
    dt*) run "$c" isotropic "$scen_dir/${c}_isotropic.json"
         run "$c" shear_p50 "$scen_dir/${c}_shear_p50.json" ;;
    s[0-9]_pk_dt*) sd=${c%%_*}; f=${c#*_pk_}; base="$root/${sd}_dt0.1/isotropic_1500"
         [ -f "$base/isotropic_iso_5kPa_end.particles.csv" ] || { echo "$c needs $base first" >&2; exit 2; }
         mkdir -p "$root/packings" "$root/$c"
         [ -f "$root/packings/${sd}_dt0.1_iso_5kPa.txt" ] || packing "$base/isotropic_iso_5kPa_end.particles.csv" "$root/packings/${sd}_dt0.1_iso_5kPa.txt"
         [ -e "$root/$c/shear_p50_1500" ] || ln -s "../${sd}_dt0.1/shear_p50_1500" "$root/$c/shear_p50_1500"
         run "$c" isotropic "$scen_dir/pk_${f}_isotropic.json" "$root/packings/${sd}_dt0.1_iso_5kPa.txt" ;;
    pk_dt*) base="$root/dt0.1/isotropic_1500"
         [ -f "$base/isotropic.final_packing.txt" ] || { echo "$c needs dt0.1's isotropic run first" >&2; exit 2; }
         mkdir -p "$root/packings"
         for h in 5 50; do
           [ -f "$root/packings/dt0.1_iso_${h}kPa.txt" ] || packing "$base/isotropic_iso_${h}kPa_end.particles.csv" "$root/packings/dt0.1_iso_${h}kPa.txt"
         done
         run "$c" isotropic "$scen_dir/${c}_isotropic.json" "$root/packings/dt0.1_iso_5kPa.txt"
         run "$c" shear_p50 "$scen_dir/${c}_shear_p50.json" "$root/packings/dt0.1_iso_50kPa.txt" ;;
    I*)  mkdir -p "$root/$c"
         [ -e "$root/$c/isotropic_1500" ] || ln -s ../dt0.1/isotropic_1500 "$root/$c/isotropic_1500"
         run "$c" shear_p50 "$scen_dir/${c}_shear_p50.json" ;;
    *) echo "unknown case $c" >&2; exit 2 ;;
  esac
done
