import re,sys,statistics as st
d={}
for l in open(sys.argv[1]):
    m=re.match(r'round=(\d+) bin=(\d+) S=(\d+)\s+integrate=([0-9.]+) rebuild=[0-9.]+ forces=([0-9.]+)\s+ns_per_particle_step=([0-9.]+)',l)
    if not m: continue
    r,b,s=int(m.group(1)),int(m.group(2)),int(m.group(3))
    d.setdefault(b,{}).setdefault(r,{})[s]=tuple(map(float,m.groups()[3:]))
for b in sorted(d):
    rows=[v for v in d[b].values() if len(v)==2]
    s1,s2=sorted(rows[0])
    ri=[v[s2][0]-v[s1][0] for v in rows]; rf=[v[s2][1]-v[s1][1] for v in rows]; rt=[v[s2][2]/v[s1][2] for v in rows]
    print(f"bin {b}: S{s2}-S{s1} integrate {st.median(ri):+.3f} ns, forces {st.median(rf):+.3f} ns, total ratio {st.median(rt):.4f} (S{s1} total median {st.median(v[s1][2] for v in rows):.2f}) n={len(rows)}")
