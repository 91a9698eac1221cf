#!/usr/bin/env bash
# Copies the session-10 5651-disk shear runs (RUN_ROOT/<preset>, binary of 29b3c93 = the defaults of
# 9430c74: shear_start_ramp 10, servo_max_strain 3e-5) into calibration/data/dem/<preset>_5651_s10 with
# runs_s4/copy_set.py (snapshots rounded to 10 significant digits, as every committed set), writes
# commit.txt / provenance.txt / time.txt, and beside each shear run the packing of the isotropic run's
# hold at its pressure (packing_iso_<p>kPa_5651.txt, x y r: the contact-network fit's input, as s6).
# The isotropic run is compared with isotropic_5651_s6 and the shear runs with shear_p<p>_5651_s6 up
# to the shear stage (compare_sets.py); the isotropic run is not copied when it equals s6.
#   docs/dem_studies/set_s10/copy_s10.sh [RUN_ROOT]   (default build/calib10_runs)
set -euo pipefail
root=$(cd "$(dirname "$0")/../../.." && pwd)
runs=${1:-$root/build/calib10_runs}
dem=$root/calibration/data/dem
cmp=$root/docs/dem_studies/set_s10/compare_sets.py
commit=29b3c93
for p in shear_p50 shear_p100 shear_p200; do
  src=$runs/$p
  [ -f "$src/DONE" ] || { echo "skip $p (not finished)"; continue; }
  dst=$dem/${p}_5651_s10
  rm -rf "$dst"
  python3 "$root/docs/dem_studies/runs_s4/copy_set.py" "$src" "$dst"
  echo "microplast-dem-$commit" > "$dst/commit.txt"
  kp=${p#shear_p}
  case $p in shear_p50) ns=4 ;; shear_p100) ns=5 ;; shear_p200) ns=6 ;; esac
  if [ "$p" = shear_p50 ]; then
    from="from the generated gas; stopped with --stop-after-steps 1000000 (in the preparation, stage prep) and resumed with --resume; that checkpoint (build/calib10_runs/prep_1M.checkpoint) is the start of the isotropic, shear_p100 and shear_p200 runs"
    { cat "$runs/time_prep_p50.txt"; cat "$runs/time_rest_p50.txt"; } > "$dst/time.txt"
    tnote="user, system, wall seconds of this run (the two parts: to step 1.0M, then to the end)"
  else
    from="--start-from the shear_p50 run's checkpoint at step 1.0M (stage prep; DemStartFrom: = the run from the gas)"
    cp "$src/time.txt" "$dst/time.txt"
    tnote="user, system, wall seconds of this run from its start at step 1.0M"
  fi
  check=$(python3 "$cmp" "$dem/${p}_5651_s6" "$dst" "$p" "$ns" | tail -1) || true
  python3 "$cmp" "$dem/${p}_5651_s6" "$dst" "$p" "$ns" > /dev/null && verdict="every row and snapshot before the shear stage (stages < $ns) equal to s6" \
    || verdict="NOT equal to s6 before the shear stage"
  # the packing of the isotropic run's hold at p (the run of this session; compared with s6's file)
  python3 - "$runs/isotropic/isotropic_iso_${kp}kPa_end.particles.csv" "$dst/packing_iso_${kp}kPa_5651.txt" "$kp" <<'PY'
import sys
part, out, kp = sys.argv[1], sys.argv[2], sys.argv[3]
lines = open(part).read().splitlines()
box = next(l.split(":", 1)[1].strip() for l in lines if l.startswith("# box:"))
rows = [l.split(",") for l in lines if not l.startswith("#")]
h = rows[0]
ix, iy, ir = h.index("x"), h.index("y"), h.index("r")
with open(out, "w") as o:
    o.write(f"# packing of isotropic_iso_{kp}kPa_end (positions only: no velocities, no contact history)\n# box {box}\n# boundary walls\n")
    for r in rows[1:]:
        o.write(f"{r[ix]} {r[iy]} {r[ir]}\n")
PY
  if cmp -s "$dst/packing_iso_${kp}kPa_5651.txt" "$dem/${p}_5651_s6/packing_iso_${kp}kPa_5651.txt"; then
    pk="byte-identical to ${p}_5651_s6/packing_iso_${kp}kPa_5651.txt (the isotropic run of this session equals isotropic_5651_s6)"
  else
    pk="DIFFERS from ${p}_5651_s6/packing_iso_${kp}kPa_5651.txt"
  fi
  steps=$(awk -F, '/^#/ {next} !k {for (i = 1; i <= NF; i++) if ($i == "step") k = i; next} {s = $k} END {print s}' "$dst/$p.timeseries.csv")
  cat > "$dst/provenance.txt" <<TXT
microplast-dem --preset $p --n-particles 5651 --seed 1 --no-vtu --no-figures --threads 1 --no-progress (presets of $commit: session-5 preparation, session-6 loading servo, numerics defaults of 9430c74: shear_start_ramp 10, servo_max_strain 3e-5 = the session-9 start of constant-p shearing, docs/dem.md "Start of shearing at every size (session 9)")
run: build/calib10 = Release build of $commit (-DMICROPLAST_WERROR=ON, 'microplast-dem 0.1.0+$commit' in the headers), nice -n 10, 1 thread, session 10 (calibration engineer); $from; last step $steps
differs from ${p}_5651_s6 (the same preset from the gas, binary of 3fa613a, old start): only the start of shearing (the shear stage); from ${p}_5651_s9: the s9 run restarted from the s6 packing without contact history, with the same new start
check (docs/dem_studies/set_s10/compare_sets.py ${p}_5651_s6 ${p}_5651_s10 $p $ns): $verdict: $check
packing_iso_${kp}kPa_5651.txt: from this session's isotropic run (isotropic_iso_${kp}kPa_end.particles.csv, positions only), $pk
time.txt: $tnote
TXT
  echo "$p: $verdict"
done
