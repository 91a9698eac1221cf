import re,sys,statistics as st
d={}
for l in open(sys.argv[1]):
    m=re.match(r'round=(\d+) cfg=\[(.*?)\] ns=([0-9.]+)',l)
    if m: d.setdefault(m.group(2),{})[int(m.group(1))]=float(m.group(3))
one=d.get('--threads 1') or d['1t']
for k,v in d.items():
    rs=sorted(v); ratios=[one[r]/v[r] for r in rs if r in one]
    print(f"{k:32s} median {st.median(v.values()):7.3f} ns   1-thread/this per round median {st.median(ratios):5.3f}  ({' '.join(f'{x:.2f}' for x in ratios)})")
