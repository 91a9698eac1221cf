import csv, sys
def rd(p): return list(csv.DictReader(l for l in open(p) if not l.startswith('#')))
f=lambda v,d=3: ('%.*f'%(d,float(v))) if v not in ('',None) else '—'
pct=lambda v: ('%+.2f'%(100*float(v))) if v not in ('',None) else '—'
P=rd('/work/main/docs/dem_studies/prep.csv')
names={'f00':'0° (walls 0°)','f05':'5°','f10':'10°','f16':'16° (presets)','f30w30':'30°, walls 30°','f60w60':'60°, walls 60°','f16sw16':'16°; platens 16° in shear','f05sw16':'5°; platens 16° in shear'}
print('| preparation | disks, seed | e end of prep | e0 (5 kPa, 16°) | Z | bilinear "yield" kPa (linear-elastic law: same p) | plastic part 200→400 / 700→1000 kPa | peak walls / LW (ε1 %) | ε_v max / end % | CPU s shear + iso |')
print('|---|---|---|---|---|---|---|---|---|---|')
order=['f00','f05','f05sw16','f10','f16','f16sw16','f30w30','f60w60']
for c in order:
    for r in sorted([r for r in P if r['case']==c], key=lambda r:(int(r['disks']),int(r['seed']))):
        y = f"{f(r['yield_bilinear_kPa'],0)} ({f(r['yield_bilinear_linear_elastic_kPa'],0)})" if r['yield_bilinear_kPa'] else '—'
        pl = f"{f(r['plastic_fraction_200_400kPa'],2)} / {f(r['plastic_fraction_700_1000kPa'],2)}" if r['plastic_fraction_200_400kPa'] else '—'
        pk = f"{f(r['peak_wall'],2)} / {f(r['peak_lw'],2)} ({f(float(r['eps1_peak_wall'])*100,1)})" if r['peak_wall'] else '—'
        ev = f"{pct(r['eps_v_max'])} / {pct(r['eps_v_end'])}" if r['eps_v_max'] else '—'
        cpu = ' + '.join(x for x in [f(r['cpu_s_shear_run'],0) if r['cpu_s_shear_run'] not in ('','nan') else '', f(r['cpu_s_iso_run'],0) if r['cpu_s_iso_run'] not in ('','nan') else ''] if x)
        print(f"| {names[c]} | {r['disks']}, {r['seed']} | {f(r['e_prep_end'],4)} | {f(r['e0_5kPa'],4)} | {f(r['Z_5kPa'],2)} | {y} | {pl} | {pk} | {ev} | {cpu} |")
if len(sys.argv)>1:
    F=rd(sys.argv[1])
    print()
    print('| case | eq. (7) a [95 %] | eq. (7) n [95 %] | R² | eq. (8) b_total [95 %] | R² | κ = a/b [95 %] | status | fit s | DEM CPU s |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    for r in F:
        ci=lambda k,v=None: f"{f(r[v or k],4)} [{f(r[k+'_lo'],4)}, {f(r[k+'_hi'],4)}]" if r[k+'_lo'] else f(r[v or k],4)
        st='ok' if r['fit_status']=='ok' else ('refused: '+('n > 1' if 'n.value' in r['fit_status'] else 'h_N ≤ 0' if 'h_N' in r['fit_status'] else r['fit_status'][:40]))
        print(f"| {r['case']} | {ci('eq7_a')} | {f(r['eq7_n'],3)}" + (f" [{f(r['eq7_n_lo'],2)}, {f(r['eq7_n_hi'],2)}]" if r['eq7_n_lo'] else '') + f" | {f(r['eq7_r2'],3)} | {ci('eq8_b','eq8_b_total')} | {f(r['eq8_r2'],2)} | {f(r['kappa'],3)}" + (f" [{f(r['kappa_lo'],2)}, {f(r['kappa_hi'],2)}]" if r['kappa_lo'] else '') + f" | {st} | {r['fit_wall_s']} | {r['dem_cpu_s'] or '—'} |")
