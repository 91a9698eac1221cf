#!/usr/bin/env python3
"""Packing file (x y r, with the box) from a microplast-dem particles snapshot: python3 mkpack.py SNAPSHOT.particles.csv OUT.txt"""
# particles.csv (id,x,y,r,...) with '# box: xlo xhi ylo yhi' -> packing text (x y r)
import sys
src, dst = sys.argv[1], sys.argv[2]
box = None; rows = []
for l in open(src):
    if l.startswith('#'):
        if l.startswith('# box:'): box = l.split(':',1)[1].split()
        continue
    if l.startswith('id'): continue
    f = l.split(','); rows.append((f[1], f[2], f[3]))
with open(dst, 'w') as o:
    o.write('# packing from %s\n# box %s\n# boundary walls\n' % (src, ' '.join(box)))
    for x, y, r in rows: o.write('%s %s %s\n' % (x, y, r))
