#!/usr/bin/env bash
# Session-7 DEM campaign at the fixed servo (issue 3 RVE study, issue 7 DEM part), one run at a time
# under nice -n 10, 1 thread, resumable (a finished run is skipped, an interrupted one resumes):
#   docs/dem_studies/rve_s7/run_s7.sh DEM_BINARY RUN_ROOT [--only-20000]
# --only-20000 (session 8): only the 20000-disk seed-1 point, shear_p50 first, then isotropic
#   (same rve() step: run_preset.sh, 1 thread, --no-vtu, --no-progress, resumable from its checkpoint).
# DEM_BINARY is microplast-dem of a clean `git archive <commit>` build, copied to a name ending in
# -<commit> (run_preset.sh writes that name to commit.txt). Runs, in this order:
#   1. the time-step / rate base case dt0.1 (1500 disks, seed 1, presets isotropic + shear_p50 at
#      0.1 dt_c, I = 1e-3) = the RVE study's 1500-disk seed-1 pair (linked, not rerun);
#   2. RVE: presets isotropic and shear_p50 at 500 disks (seeds 1-3) and 1500 disks (seeds 2, 3);
#   3. the rest of the time-step / rate campaign (dt0.2, I3e-3, dt0.05, I3e-4, then pk_dt0.1,
#      pk_dt0.2, pk_dt0.05 on one specimen), scenarios from docs/dem_studies/dt_rate_s7/scenarios.
# Layout: RUN_ROOT/campaign/<case>/{isotropic,shear_p50}_1500/ (run_campaign.sh) and
# RUN_ROOT/rve/<preset>_<N>_s<seed>/ (runs_s4/run_preset.sh), read by rve_s7/analyze.py and
# dt_rate/analyze.py.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
studies=$(dirname "$here")
dem=$1; root=$2; only=${3:-}
[ -z "$only" ] || [ "$only" = --only-20000 ] || { echo "unknown option $only (--only-20000)" >&2; exit 2; }
export SCENARIOS=$studies/dt_rate_s7/scenarios
commit=${COMMIT:-$(basename "$dem")}
mkdir -p "$root/rve"
rve() {  # preset N seed
  local d="$root/rve/$1_$2_s$3"
  if [ -f "$d/$1.final_packing.txt" ]; then echo "done already: $1 $2 s$3"; return; fi
  echo "$(date -u +%H:%M:%S) start $1 $2 s$3"
  "$studies/runs_s4/run_preset.sh" "$dem" "$d" "$1" "$2" "$3" --threads 1 --no-progress
  echo "$(date -u +%H:%M:%S) done $1 $2 s$3: $(tail -1 "$d/time.txt")"
}
if [ "$only" = --only-20000 ]; then
  rve shear_p50 20000 1; rve isotropic 20000 1
  exit 0
fi
"$studies/dt_rate/run_campaign.sh" "$dem" "$root/campaign" dt0.1
for p in isotropic shear_p50; do
  l="$root/rve/${p}_1500_s1"
  [ -e "$l" ] || ln -s "../campaign/dt0.1/${p}_1500" "$l"
  echo "$commit" > "$root/campaign/dt0.1/${p}_1500/commit.txt"
done
for s in 1 2 3; do rve isotropic 500 $s; rve shear_p50 500 $s; done
for s in 2 3; do rve isotropic 1500 $s; rve shear_p50 1500 $s; done
"$studies/dt_rate/run_campaign.sh" "$dem" "$root/campaign" dt0.2 I3e-3 dt0.05 I3e-4 pk_dt0.1 pk_dt0.2 pk_dt0.05
echo "$(date -u +%H:%M:%S) campaign finished"
