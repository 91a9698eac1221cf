#!/usr/bin/env bash
# Time per load step and per Newton iteration of the meshed scene with 1 and
# 2 MPI ranks and three linear solvers (issue 6, docs/performance.md):
# Trilinos Amesos KLU (gathers the matrix on one rank), Amesos MUMPS
# (distributed factorization) and GMRES with ML AMG (since session 40; before,
# every gmres-amg run ended in an MPI abort). Runs are interleaved (1 KLU, 2 KLU, 1 MUMPS,
# 2 MUMPS, 1 GMRES, 2 GMRES, repeated ROUNDS times; SOLVERS="mumps" for one solver only, RANKS="1" for one
# rank only) so that a change of the machine's load hits
# every configuration alike; each run's summary.csv gives the medians over
# its shear steps; this script writes one row per run to OUT/timing_runs.csv
# (solver 0 KLU, 1 MUMPS, 2 GMRES + AMG; completed 0 for a run that stopped, left out of the medians)
# and prints the median over the rounds per configuration.
#
#   fe_demo/parallel_timing.sh build/fe/fe_demo/microplast-fe-biaxial OUT [ROUNDS] [NX NY STEPS]
#
# Default: 3 rounds, the shear-band scene on 32 x 48 Q2 cells (12 738 dofs),
# 20 shear steps to eps_1 = 1 % (through the peak), no refinement, no VTU.
set -euo pipefail
fe=${1:?usage: parallel_timing.sh path/to/microplast-fe-biaxial OUT [ROUNDS] [NX NY STEPS]}
out=${2:?usage}
rounds=${3:-3}
nx=${4:-32}
ny=${5:-48}
steps=${6:-20}
here=$(cd "$(dirname "$0")" && pwd)
mpirun=$(command -v mpirun || command -v mpiexec)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$out"
tmp=$(mktemp "$out/.timing.XXXXXX")
trap 'rm -f "$tmp"' EXIT  # (an aborted run leaves no temporary; after the mv there is nothing to remove)
header=""
for round in $(seq 1 "$rounds"); do
  for solver in ${SOLVERS:-direct mumps gmres-amg}; do
    for ranks in ${RANKS:-1 2}; do
      name="r${round}_${solver}_np${ranks}"
      cmd=("$fe" "$here/shear_band.prm" --set "Scene/Output directory=$out/$name" --set "Geometry/Cells in x=$nx"
        --set "Geometry/Cells in y=$ny" --set "Refinement/Cycles=0" --set "Loading/Shear steps=$steps"
        --set "Loading/Axial strain=$(awk -v s="$steps" 'BEGIN { printf "%.6g", 0.0005 * s }')"
        --set "Output/VTU every=0" --set "Output/PNG=false" --set "Newton/Linear solver=$solver")
      [ "$ranks" -gt 1 ] && cmd=("$mpirun" --oversubscribe --mca mpi_yield_when_idle 1 -np "$ranks" "${cmd[@]}")
      t0=$(date +%s.%N)
      completed=1
      "${cmd[@]}" > "$out/$name.log" 2>&1 || { completed=0; echo "  $name FAILED (see $out/$name.log)"; }
      t1=$(date +%s.%N)
      load=$(cut -d' ' -f1 /proc/loadavg)
      s="$out/$name/summary.csv"
      [ -f "$s" ] || continue
      if [ -z "$header" ]; then
        header="run,solver,completed,wall_seconds,load_average,$(grep -v '^#' "$s" | head -1)"
        echo "# what: fe_demo/parallel_timing.sh $rounds rounds, ${nx}x${ny} Q2 cells, $steps shear steps; load_average = 1-min load at the end of the run" > "$tmp"
        echo "$header" >> "$tmp"
      fi
      code=$(case $solver in direct) echo 0 ;; mumps) echo 1 ;; *) echo 2 ;; esac)
      echo "$name,$code,$completed,$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }'),$load,$(grep -v '^#' "$s" | sed -n 2p)" >> "$tmp"
      echo "  $name: wall $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s, load $load"
    done
  done
done
mv "$tmp" "$out/timing_runs.csv"
chmod 644 "$out/timing_runs.csv"
# medians over the rounds per (solver, ranks)
tmp=$(mktemp "$out/.medians.XXXXXX")
awk -F, '
  /^#/ || $1 == "run" { if ($1 == "run") for (i = 1; i <= NF; i++) col[$i] = i; next }
  $3 == 0 { next }  # a run that stopped
  { key = ($2 == 0 ? "klu" : $2 == 1 ? "mumps" : "gmres-amg") " np" $(col["ranks"]); n[key]++;
    s[key, n[key]] = $(col["median_step_seconds"]); it[key, n[key]] = $(col["median_iteration_seconds"]); w[key, n[key]] = $4 }
  function med(a, k, m,   i, j, t, v) { for (i = 1; i <= m; i++) v[i] = a[k, i];
    for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
    return m % 2 ? v[(m + 1) / 2] : 0.5 * (v[m / 2] + v[m / 2 + 1]) }
  END { printf "%-14s %6s %16s %20s %10s\n", "config", "runs", "s/load step", "s/Newton iteration", "wall s";
        for (k in n) printf "%-14s %6d %16.4f %20.5f %10.1f\n", k, n[k], med(s, k, n[k]), med(it, k, n[k]), med(w, k, n[k]) }
' "$out/timing_runs.csv" > "$tmp"
mv "$tmp" "$out/timing_medians.txt"
chmod 644 "$out/timing_medians.txt"
cat "$out/timing_medians.txt"
