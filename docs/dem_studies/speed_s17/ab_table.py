import re,sys,statistics as st
d={}
for l in open(sys.argv[1]):
    m=re.match(r'round=(\d+) bin=(\d+) ns=([0-9.]+)',l)
    if m: d.setdefault(int(m.group(2)),{})[int(m.group(1))]=float(m.group(3))
base=d[0]
for b,v in sorted(d.items()):
    rr=[v[r]/base[r] for r in v if r in base]
    print(f"bin {b}: median {st.median(v.values()):.3f} ns; paired ratio to bin 0 median {st.median(rr):.4f}, faster in {sum(x<1 for x in rr)}/{len(rr)}")
