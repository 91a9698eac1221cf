#!/usr/bin/env bash
# Side-by-side throughput of microplast-dem-bench and LAMMPS (gran/hooke/history) on the
# dense periodic 5651-disk packing, same contact law (k_n 9e9, k_t 3e8, tan 16 deg), same
# dashpots (0.3 x Table 1, referenced to a small-small pair, explicit), dt = 0.1*2 sqrt(m_s/k_n),
# skin 0.15 d_small, same mode (biaxial: y at 0.01/s, sigma_xx servo to 100 kPa), same steps.
#
#   scripts/bench_dem_vs_lammps.sh [build-dir]
# Environment: OUTDIR [/tmp/microplast-dem-bench]  ROUNDS [5]  NSTEPS [20000]
#              LAMMPS_NP2 [1: also time LAMMPS on 2 MPI ranks]
#              PEER_BENCH [unset: path of another microplast-dem-bench, e.g. built from an
#                          older commit, timed in the same rounds on 1 and 2 threads, so that
#                          the change between two versions is a side-by-side ratio]
#              VCPUS [1: also time the 1-thread run pinned to each of the first two CPUs of
#                     the affinity mask in every round (taskset), and print the 2-thread
#                     speed-up against the faster and the slower of them and the fraction of
#                     two processes' throughput 1/(1/t_cpu0 + 1/t_cpu1) the 2-thread step
#                     reaches (session 17: this VM's vCPUs change speed by phases, and the
#                     unpinned 1-thread run lands on either)]
#              GENERIC [1: also time the same binary forced onto its generic SSE2 kernels
#                       (MICROPLAST_DEM_ISA=generic) on 1 and 2 threads in every round; the
#                       default runs use the kernel level the CPU supports (isa= in the logs)]
# Installs the Debian package `lammps` if `lmp` is missing (benchmark only, not a build
# dependency). Both codes start from packing_5651.txt WITHOUT contact history and re-settle
# it for WARMUP untimed steps under the same stress servo (Berendsen, 100 kPa on both axes,
# tau 1 ms, modulus 1 GPa; the file carries no tangential springs, see bench/README.md), then
# time NSTEPS steps of the biaxial mode of bench.in. (USE_RESTART=1: LAMMPS uses instead the
# restart built by run_lammps_anchor.sh, ~4 min on an idle machine.) Then ROUNDS interleaved rounds
#   LAMMPS 1 rank | microplast 1 thread | microplast 2 threads [| LAMMPS 2 ranks] [| peer 1 | peer 2]
#   [| generic 1 | generic 2]
# and prints per-round ratios, medians, the ratio to LAMMPS and the thread speed-up (wall
# time per particle-step, 1 vs 2 threads of the same binary in the same round). Last line:
#   dem_vs_lammps_ratio=<LAMMPS ns / microplast ns, 1 thread, medians>
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build/dem}" && pwd)
bench=$build/calibration/dem/microplast-dem-bench
[ -x "$bench" ] || bench=$(find "$build" -name microplast-dem-bench -type f -perm -u+x | head -n 1)
[ -x "$bench" ] || { echo "microplast-dem-bench not found under $build (build target microplast-dem-bench)" >&2; exit 1; }
shared=${SHARED:-/work/shared/bench}
OUTDIR=${OUTDIR:-/tmp/microplast-dem-bench}
ROUNDS=${ROUNDS:-5}
NSTEPS=${NSTEPS:-20000}
WARMUP=${WARMUP:-20000}
USE_RESTART=${USE_RESTART:-0}
LAMMPS_NP2=${LAMMPS_NP2:-1}
PEER_BENCH=${PEER_BENCH:-}
GENERIC=${GENERIC:-1}
VCPUS=${VCPUS:-1}
cpus=()
if [ "$VCPUS" = 1 ]; then
  if command -v taskset >/dev/null 2>&1; then
    mapfile -t cpus < <(taskset -cp $$ | sed 's/.*: //' | tr ',' '\n' |
                        awk -F- '{if (NF == 2) for (c = $1; c <= $2; ++c) print c; else print $1}' | head -n 2)
  fi
  [ "${#cpus[@]}" = 2 ] || { echo "VCPUS=1 needs taskset and two CPUs in the affinity mask; timing without it" >&2; VCPUS=0; }
fi
[ -z "$PEER_BENCH" ] || [ -x "$PEER_BENCH" ] || { echo "PEER_BENCH=$PEER_BENCH is not an executable" >&2; exit 1; }
packing=$shared/packing_5651.txt

if ! command -v lmp >/dev/null 2>&1; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends lammps
fi
mkdir -p "$OUTDIR"
if [ "$USE_RESTART" = 1 ] && [ ! -f "$OUTDIR/dense_5651.restart" ]; then
  echo "building the LAMMPS restart of the packing (once) in $OUTDIR ..."
  OUTDIR="$OUTDIR" REPS=1 NP_LIST=1 NSTEPS=1000 bash "$shared/lammps/run_lammps_anchor.sh" > "$OUTDIR/prep_anchor.log" 2>&1
fi
cd "$OUTDIR"
cp "$shared"/lammps/common.in "$shared"/lammps/bench.in .
# LAMMPS data file of the packing (atom_style sphere: id type diameter density x y z)
awk '/^# box/ {gsub(/[=(]/," "); n=split($0,a," "); k=0; for(i=1;i<=n;i++) if (a[i] ~ /^-?[0-9.]+(e-?[0-9]+)?$/) b[k++]=a[i];
                xlo=b[0]; xhi=b[1]; ylo=b[2]; yhi=b[3]; next}
     /^#/ {next}
     NF>=3 {x[++N]=$1; y[N]=$2; r[N]=$3}
     END {printf "LAMMPS data from packing_5651.txt\n\n%d atoms\n1 atom types\n\n%s %s xlo xhi\n%s %s ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n", N, xlo, xhi, ylo, yhi;
          for (i=1;i<=N;i++) printf "%d 1 %.12g 2700 %.12g %.12g 0\n", i, 2*r[i], x[i], y[i]}' "$packing" > packing_5651.data
cat > bench_from_packing.in <<'LMP'
include common.in
variable nsteps index 20000
variable warmup index 20000
units si
dimension 2
atom_style sphere
boundary p p p
comm_modify vel yes
read_data packing_5651.data
set type 1 density/disc ${rho}
pair_style gran/hooke/history ${kn} ${kt} ${gn} ${gt} ${mu} 1
pair_coeff * *
timestep ${dt}
neighbor ${skin} bin
neigh_modify delay 0 every 1 check yes
fix nve all nve/sphere disc
fix e2d all enforce2d
thermo_style custom step time lx ly press pxx pyy ke
thermo 5000
# untimed re-settling under the stress servo (as microplast-dem-bench --warmup)
fix pb all press/berendsen x 1.0e5 1.0e5 0.001 y 1.0e5 1.0e5 0.001 couple none modulus 1.0e9 dilate all
run ${warmup}
unfix pb
# timed: biaxial mode of bench.in
fix def all deform 1 y erate -0.01 remap x
fix pb all press/berendsen x 1.0e5 1.0e5 0.001 modulus 1.0e9 dilate all
run ${nsteps}
LMP

lammps_ns() {  # np -> ns per particle-step of one bench.in run
  local np=$1 log=lmp_np$1_r$2.log
  local args
  if [ "$USE_RESTART" = 1 ]; then
    args=(-in bench.in -var nsteps "$NSTEPS" -var mode biaxial -var erate 0.01 -var restart dense_5651.restart
          -var skinf 0.15 -var dampfac 0.3 -log "$log" -screen none)
  else
    args=(-in bench_from_packing.in -var nsteps "$NSTEPS" -var warmup "$WARMUP" -log "$log" -screen none)
  fi
  if [ "$np" = 1 ]; then lmp "${args[@]}"; else mpirun --allow-run-as-root -np "$np" lmp "${args[@]}" > /dev/null; fi
  # the timed run is the last "Loop time" line
  awk -v n="$NSTEPS" '/^Loop time of/ && $9==n {v=$4/(n*$12)*1e9} END {printf "%.3f\n", v}' "$log"
}
ours_ns() {  # threads round [binary tag [isa [cpu]]] -> ns per particle-step
  local exe=${3:-$bench} tag=${4:-dem} isa=${5:-auto} cpu=${6:-}
  local pin=(); [ -n "$cpu" ] && pin=(taskset -c "$cpu")
  MICROPLAST_DEM_ISA=$isa "${pin[@]}" "$exe" "$packing" "$NSTEPS" --threads "$1" --warmup "$WARMUP" > "${tag}_t$1_r$2.log"
  tail -n 1 "${tag}_t$1_r$2.log" | sed 's/^ns_per_particle_step=//'
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.2f", a/b}'; }
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR]=$1} END{print v[int((NR+1)/2)]}'; }

echo "host: $(nproc) cores; load at start: $(cut -d' ' -f1-3 /proc/loadavg); $(lmp -h | awk '/Large-scale/ {print; exit}')"
echo "microplast: $bench ($(MICROPLAST_DEM_ISA=auto "$bench" "$packing" 1 --warmup 1 | grep '^kernel='))"
[ -n "$PEER_BENCH" ] && echo "peer: $PEER_BENCH"
L1=""; L2=""; D1=""; D2=""; P1=""; P2=""; G1=""; G2=""; VF=""; VS=""; VC=""
for r in $(seq 1 "$ROUNDS"); do
  load=$(cut -d' ' -f1 /proc/loadavg)
  l1=$(lammps_ns 1 "$r"); d1=$(ours_ns 1 "$r"); d2=$(ours_ns 2 "$r")
  l2=""; [ "$LAMMPS_NP2" = 1 ] && l2=$(lammps_ns 2 "$r")
  p1=""; p2=""
  if [ -n "$PEER_BENCH" ]; then p1=$(ours_ns 1 "$r" "$PEER_BENCH" peer); p2=$(ours_ns 2 "$r" "$PEER_BENCH" peer); fi
  g1=""; g2=""
  if [ "$GENERIC" = 1 ]; then g1=$(ours_ns 1 "$r" "$bench" generic generic); g2=$(ours_ns 2 "$r" "$bench" generic generic); fi
  c0=""; c1=""
  if [ "$VCPUS" = 1 ]; then c0=$(ours_ns 1 "$r" "$bench" cpu"${cpus[0]}" auto "${cpus[0]}"); c1=$(ours_ns 1 "$r" "$bench" cpu"${cpus[1]}" auto "${cpus[1]}"); fi
  echo "round $r (load $load): lammps_1rank=$l1 microplast_1thread=$d1 microplast_2threads=$d2 ${l2:+lammps_2ranks=$l2 }${p1:+peer_1thread=$p1 peer_2threads=$p2 }${g1:+generic_1thread=$g1 generic_2threads=$g2 }${c0:+1thread_cpu${cpus[0]}=$c0 1thread_cpu${cpus[1]}=$c1 }ns/particle-step"
  echo "round $r shares of the 2-thread run: $(grep '^shares=' "dem_t2_r$r.log" | sed 's/ (share_counts.*//')${p1:+; peer: $(grep -c '^shares=' "peer_t2_r$r.log" >/dev/null && grep '^shares=' "peer_t2_r$r.log" | sed 's/ (share_counts.*//' || echo 'one fixed half per thread')}"
  # (session 18: the two-range partition's border, border entries and rebalances; older benches print no such line)
  if grep -q '^partition=' "dem_t2_r$r.log"; then echo "round $r $(grep '^partition=' "dem_t2_r$r.log")"; fi
  echo "round $r ratios: lammps/microplast_1thread=$(ratio "$l1" "$d1") speedup_1_to_2=$(ratio "$d1" "$d2")${p1:+ peer/microplast_1thread=$(ratio "$p1" "$d1") peer/microplast_2threads=$(ratio "$p2" "$d2") peer_speedup=$(ratio "$p1" "$p2")}${g1:+ lammps/generic_1thread=$(ratio "$l1" "$g1") generic_speedup=$(ratio "$g1" "$g2") generic/microplast_1thread=$(ratio "$g1" "$d1")}"
  if [ -n "$c0" ]; then
    read -r vf vs vc < <(awk -v a="$c0" -v b="$c1" -v d="$d2" \
      'BEGIN{printf "%.2f %.2f %.3f\n", (a < b ? a : b) / d, (a > b ? a : b) / d, 1 / (1 / a + 1 / b) / d}')
    echo "round $r vCPUs: speedup_vs_faster_vcpu=$vf speedup_vs_slower_vcpu=$vs fraction_of_two_processes=$vc"
    VF="$VF $vf"; VS="$VS $vs"; VC="$VC $vc"
  fi
  L1="$L1 $l1"; D1="$D1 $d1"; D2="$D2 $d2"; L2="$L2 $l2"; P1="$P1 $p1"; P2="$P2 $p2"; G1="$G1 $g1"; G2="$G2 $g2"
done
ml1=$(echo "$L1" | median); md1=$(echo "$D1" | median); md2=$(echo "$D2" | median)
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "median lammps_1rank_ns=$ml1"
[ "$LAMMPS_NP2" = 1 ] && echo "median lammps_2ranks_ns=$(echo "$L2" | median)"
echo "median microplast_1thread_ns=$md1"
echo "median microplast_2threads_ns=$md2"
if [ -n "$PEER_BENCH" ]; then
  mp1=$(echo "$P1" | median); mp2=$(echo "$P2" | median)
  echo "median peer_1thread_ns=$mp1"
  echo "median peer_2threads_ns=$mp2"
  echo "peer_over_microplast_1thread=$(ratio "$mp1" "$md1") peer_over_microplast_2threads=$(ratio "$mp2" "$md2") (medians)"
fi
if [ "$GENERIC" = 1 ]; then
  mg1=$(echo "$G1" | median); mg2=$(echo "$G2" | median)
  echo "median generic_1thread_ns=$mg1"
  echo "median generic_2threads_ns=$mg2"
  echo "generic: dem_vs_lammps_ratio=$(ratio "$ml1" "$mg1") thread_speedup_1_to_2=$(ratio "$mg1" "$mg2") generic_over_microplast_1thread=$(ratio "$mg1" "$md1") (medians)"
fi
if [ "$VCPUS" = 1 ]; then
  echo "vCPUs (medians of the rounds): speedup_vs_faster_vcpu=$(echo "$VF" | median) speedup_vs_slower_vcpu=$(echo "$VS" | median) fraction_of_two_processes=$(echo "$VC" | median)"
fi
echo "thread_speedup_1_to_2=$(ratio "$md1" "$md2")"
echo "ratio_2threads_vs_lammps_1rank=$(ratio "$ml1" "$md2")"
echo "dem_vs_lammps_ratio=$(ratio "$ml1" "$md1")"
