#!/bin/bash
# usage: phase_ab.sh N binA binB [extra args]: per iteration T1(A), ind2(A), T2(A), T2(B) (short runs);
# prints each iteration; the summary keeps the iterations where ind2/T1 < 0.55 (two full cores)
N=$1; A=$2; B=$3; shift 3
P=/work/shared/bench/packing_5651.txt
S=3000; W=1000
ns() { "$@" | awk -F= '/^ns_per_particle_step/{print $2}'; }
for i in $(seq $N); do
  t1=$(ns $A $P $S --warmup $W)
  ind=$(ns $A $P $S --warmup $W --independent 2)
  a=$(ns $A $P $S --warmup $W --threads 2 "$@")
  b=$(ns $B $P $S --warmup $W --threads 2 "$@")
  a2=$(ns $A $P $S --warmup $W --threads 2 "$@")
  echo "$t1 $ind $a $b $a2"
done | python3 -c '
import sys, statistics as st
rows=[list(map(float,l.split())) for l in sys.stdin if l.strip()]
for r in rows: print("T1 %.2f ind2 %.2f (%.3f)  A %.2f  B %.2f  A %.2f  B/A %.4f" % (r[0], r[1], r[1]/r[0], r[2], r[3], r[4], 2*r[3]/(r[2]+r[4])))
good=[r for r in rows if r[1]/r[0] < 0.55]
if good:
  print("two-core iterations %d: speed-up A %.3f B %.3f, B/A median %.4f" % (len(good), st.median([r[0]*2/(r[2]+r[4]) for r in good]), st.median([r[0]/r[3] for r in good]), st.median([2*r[3]/(r[2]+r[4]) for r in good])))
else: print("no two-core iteration")
'
