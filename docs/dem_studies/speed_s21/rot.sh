#!/bin/bash
# usage: [THREADS=1] rot.sh N cmd1 cmd2 ...: N rounds, each runs every command once (THREADS threads, default 2;
# STEPS timed steps, default 3000, after WARMUP, default 1000, of the bench packing), the order rotated by one command per round;
# prints per command its median time and the median over rounds of (its time) / (cmd1's time in the same round).
# A command is an executable (a bench binary, or a wrapper script that sets an environment
# variable or taskset and execs one); it gets the bench arguments appended.
N=$1; shift
P=${P:-/work/shared/bench/packing_5651.txt}
K=$#
cmds=("$@")
for r in $(seq 0 $((N-1))); do
  line=""
  declare -a res=()
  for k in $(seq 0 $((K-1))); do
    idx=$(( (k + r) % K ))
    v=$(${cmds[$idx]} "$P" "${STEPS:-3000}" --warmup "${WARMUP:-1000}" --threads "${THREADS:-2}" 2>/dev/null | awk -F= '/^ns_per_particle_step/{print $2}')
    res[$idx]=$v
  done
  echo "${res[*]}"
done | python3 -c '
import sys, statistics as st
names = sys.argv[1:]
rows = [list(map(float, l.split())) for l in sys.stdin if l.strip()]
for k, n in enumerate(names):
    r = sorted(row[k] / row[0] for row in rows)
    q = st.quantiles(r, n=4) if len(r) > 1 else [r[0], r[0], r[0]]
    print("%-28s median %.3f ns  ratio to first %.4f (quartiles %.4f %.4f)" % (n, st.median(row[k] for row in rows), st.median(r), q[0], q[2]))
' "${cmds[@]}"
