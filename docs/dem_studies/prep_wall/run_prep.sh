#!/usr/bin/env bash
# Preparation stage only (preset shear_p50's "prep" + the 5 kPa hold) at a given size and seed,
# with optional overrides of the prep stage's wall-law fields. Writes RUN_ROOT/<tag>/.
#   docs/dem_studies/prep_wall/run_prep.sh BUILD_DIR RUN_ROOT N SEED [FIELD=VALUE ...]
# e.g. run_prep.sh build/demphys /tmp/prepwall 500 1 approach_wall_speed=0.005
set -euo pipefail
build=$1; root=$2; n=$3; seed=$4; shift 4
dem="$build/calibration/dem/microplast-dem"
tag="n${n}_s${seed}"
for kv in "$@"; do tag="${tag}_${kv//=/}"; done
out="$root/$tag"; mkdir -p "$out"
"$dem" --print-preset shear_p50 | python3 -c '
import json, sys
j = json.load(sys.stdin)
j["name"] = "prep"; j["stages"] = j["stages"][:2]
j["specimen"]["n_particles"] = int(sys.argv[1]); j["specimen"]["seed"] = int(sys.argv[2])
j["output"] = {"directory": sys.argv[3], "vtu": False, "figures": False, "progress": True}
for kv in sys.argv[4:]:
    k, v = kv.split("="); j["stages"][0][k] = float(v)
json.dump(j, open(sys.argv[3] + "/prep.json", "w"), indent=1)' "$n" "$seed" "$out" "$@"
start=$(date +%s.%N)
/usr/bin/time -f "%U %S %e" -o "$out/time.txt" nice -n 10 "$dem" --scenario "$out/prep.json" --resume --no-progress
echo "$tag done: $(cat "$out/time.txt") (user sys wall s); commit $(git -C "$(dirname "$0")" rev-parse --short HEAD)" | tee "$out/done.txt"
