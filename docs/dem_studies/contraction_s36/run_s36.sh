#!/usr/bin/env bash
# Session 36: the contraction at the start of constant-p shearing (p = 50 kPa), interior against wall layer,
# at 500, 1500 and 5651 disks (docs/dem.md, "Why 1500 disks contract more at the start of shearing").
#   docs/dem_studies/contraction_s36/run_s36.sh BUILD_DIR OUT_DIR
# DEM: about 17 min for the five 5651-disk runs (2 threads each), 6 min for the 1500- and 500-disk runs (one
# thread, two at a time), 5 min for the two dense 1500-disk campaigns on the 2-core machine. Then interior_strain.py (contraction_s36.csv, _summary.csv) and the
# figure (contraction_s36.png). Session 36 ran the same commands by hand into /tmp/s36 (the paths in the tables).
set -euo pipefail
build=$(cd "$1" && pwd); mkdir -p "$2"; out=$(cd "$2" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
dem=$build/calibration/dem/microplast-dem
run() {  # run NAME ARGS...: one DEM run into $out/NAME, its wall time in $out/NAME.time
  local name=$1; shift
  /usr/bin/time -f '%e s' -o "$out/$name.time" "$dem" "$@" --output "$out/$name" --no-vtu --no-progress --no-figures \
    > "$out/$name.log" 2>&1
}
# The shear_p50 preset at 1500 disks with its preparation's friction at 25 deg (20 deg) instead of 30: a denser
# 1500-disk start (the preset's 'prep' stage is stages[0]).
"$dem" --print-preset shear_p50 > "$out/shear_p50_preset.json"
for phi_seed in 25:1 25:2 25:3 20:1; do
  phi=${phi_seed%:*}; seed=${phi_seed#*:}
  python3 - "$out/shear_p50_preset.json" "$out/shear_p50_1500_prep${phi}_s$seed.json" "$phi" "$seed" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
phi, seed = float(sys.argv[3]), int(sys.argv[4])
j['specimen']['n_particles'], j['specimen']['seed'] = 1500, seed
j['stages'][0]['friction_angle_deg'] = phi
j['description'] = f"shear_p50 preset at 1500 disks, seed {seed}, preparation friction {phi:g} deg instead of 30"
json.dump(j, open(sys.argv[2], 'w'), indent=1)
PY
done
# 1500 and 500 disks, one thread each, two at a time
pids=()
lane() { for job in "$@"; do eval "$job"; done; }
lane "run shear_p50_1500_s1 --preset shear_p50 --n-particles 1500 --seed 1 --threads 1" \
     "run shear_p50_1500_s3 --preset shear_p50 --n-particles 1500 --seed 3 --threads 1" \
     "run shear_p50_1500_prep25_s2 --scenario $out/shear_p50_1500_prep25_s2.json --threads 1" \
     "run shear_p50_1500_prep20_s1 --scenario $out/shear_p50_1500_prep20_s1.json --threads 1" &
pids+=($!)
lane "run shear_p50_1500_s2 --preset shear_p50 --n-particles 1500 --seed 2 --threads 1" \
     "run shear_p50_1500_prep25_s1 --scenario $out/shear_p50_1500_prep25_s1.json --threads 1" \
     "run shear_p50_1500_prep25_s3 --scenario $out/shear_p50_1500_prep25_s3.json --threads 1" \
     "run shear_p50_500_s1 --preset shear_p50 --n-particles 500 --seed 1 --threads 1" &
pids+=($!)
wait "${pids[@]}"
# 5651 disks: the embedded default's constant-p runs at 50 kPa (seed 1 = calibration/data/dem/shear_p50_5651_s15,
# seeds 2-5 = shear_p50_5651_s15_seed<k>, whose committed copies keep no particles.csv), 2 threads each
for seed in 1 2 3 4 5; do run shear_p50_5651_s$seed --preset shear_p50 --n-particles 5651 --seed $seed --threads 2; done
# The whole campaign (isotropic + constant p at 50, 100, 200 kPa) of the 25-deg preparation for seeds 1 and 3, in
# the layout regenerate_default.sh --disks 1500 reads, and its fit (fits_s36.csv; seed 1's eq. (7) n comes out
# outside (0, 1] and run refuses it)
for seed in 1 3; do
  camp=$out/dense_prep25_s$seed; mkdir -p "$camp"
  ln -sfn "$out/shear_p50_1500_prep25_s$seed" "$camp/shear_p50_1500"
  for preset in isotropic shear_p100 shear_p200; do
    "$dem" --print-preset $preset > "$camp/$preset.preset.json"
    python3 - "$camp/$preset.preset.json" "$camp/${preset}_1500.json" "$seed" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert j['stages'][0]['name'] == 'prep'
j['specimen']['n_particles'], j['specimen']['seed'] = 1500, int(sys.argv[3])
j['stages'][0]['friction_angle_deg'] = 25.0
json.dump(j, open(sys.argv[2], 'w'), indent=1)
PY
    /usr/bin/time -f '%e s' -o "$camp/$preset.time" "$dem" --scenario "$camp/${preset}_1500.json" --threads 1 \
      --output "$camp/${preset}_1500" --no-vtu --no-progress --no-figures > "$camp/$preset.log" 2>&1
  done
  "$here/../../../calibration/analysis/regenerate_default.sh" --build "$build" --disks 1500 --dem-dir "$camp" \
    --dry-run --work "$camp/fit" > "$camp/fit.log" 2>&1 || echo "seed $seed: the fit refused (see $camp/fit.log)"
done
# the committed tables and the figure (from the repository root, as contraction_s36.gp expects)
cd "$here/../../.."
python3 "$here/interior_strain.py" "$here/contraction_s36.csv" \
  "$out"/shear_p50_5651_s{1,2,3,4,5} "$out"/shear_p50_1500_s{1,2,3} "$out"/shear_p50_1500_prep25_s{1,2,3} \
  "$out"/shear_p50_1500_prep20_s1 "$out"/shear_p50_500_s1
gnuplot "$here/contraction_s36.gp"
