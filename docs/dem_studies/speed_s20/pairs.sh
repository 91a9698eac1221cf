#!/bin/bash
# usage: pairs.sh N binA binB [bench args]: N pairs of 2-thread runs (3000 steps after 1000),
# the order alternating (AB, BA, ...); prints every pair's B/A and the median and quartiles
N=$1; A=$2; B=$3; shift 3
P=${P:-/work/shared/bench/packing_5651.txt}
ns() { "$@" | awk -F= '/^ns_per_particle_step/{print $2}'; }
for i in $(seq "$N"); do
  if (( i % 2 )); then a=$(ns "$A" "$P" 3000 --warmup 1000 --threads 2 "$@"); b=$(ns "$B" "$P" 3000 --warmup 1000 --threads 2 "$@")
  else b=$(ns "$B" "$P" 3000 --warmup 1000 --threads 2 "$@"); a=$(ns "$A" "$P" 3000 --warmup 1000 --threads 2 "$@"); fi
  echo "$a $b"
done | python3 -c '
import sys, statistics as st
rows = [list(map(float, l.split())) for l in sys.stdin if l.strip()]
r = sorted(b / a for a, b in rows)
for a, b in rows: print("A %.3f B %.3f B/A %.4f" % (a, b, b / a))
q = st.quantiles(r, n=4)
print("pairs %d: B/A median %.4f (quartiles %.4f %.4f); A median %.3f, B median %.3f ns" % (len(r), st.median(r), q[0], q[2], st.median([a for a, _ in rows]), st.median([b for _, b in rows])))
'
