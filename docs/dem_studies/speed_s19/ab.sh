#!/bin/bash
# usage: ab.sh N "cmdA" "cmdB"  -> paired ratios B/A of ns_per_particle_step
N=$1; A=$2; B=$3
P=/work/shared/bench/packing_5651.txt
ra=(); rb=(); rr=()
for i in $(seq $N); do
  a=$(eval "$A" | awk -F= '/^ns_per_particle_step/{print $2}')
  b=$(eval "$B" | awk -F= '/^ns_per_particle_step/{print $2}')
  ra+=($a); rb+=($b); rr+=($(python3 -c "print($b/$a)"))
done
python3 - "${ra[*]}" "${rb[*]}" "${rr[*]}" <<'PY'
import sys,statistics as st
a=list(map(float,sys.argv[1].split())); b=list(map(float,sys.argv[2].split())); r=list(map(float,sys.argv[3].split()))
print("A median %.3f  B median %.3f  B/A paired median %.4f  (ratios %s)"%(st.median(a),st.median(b),st.median(r)," ".join("%.3f"%x for x in r)))
PY
