#!/usr/bin/env python3
"""Preparation study: numbers and figures from the campaign runs (run_campaign.sh).

  python3 docs/dem_studies/prep/analyze.py RUN_ROOT [--commit SHA]

RUN_ROOT/<case>_<disks>_s<seed>/{shear_p50,isotropic}_<disks>/ as written by run_campaign.sh.
Writes (next to this file's parent, docs/dem_studies/):
  prep.csv        one row per run pair: preparation, e at the end of the preparation (at the
                  preparation friction), e0 and Z at the 5 kPa hold (working friction 16 deg),
                  e at 1 MPa, apparent yield stress of e-lg p (bilinear construction), plastic
                  part of the loading before each unload-reload cycle, constant-p 50 kPa peak
                  sigma1/sigma3 (walls / Love-Weber, stresses averaged over a 0.5 % eps1 window),
                  residual (last 2 %), eps_v max / at max / end, CPU seconds
  prep.png        e0 against the preparation friction; peak against e0 (PNG + gnuplot script)
  prep_elgp.csv/.png   e-lg p of the isotropic runs (1500 disks), fig3 panels of the shear runs
  runs/prep/<run>.{shear,elgp}.csv   the shear stage (6 digits) and the hold ends of every run
"""
import csv, glob, math, os, re, subprocess, sys

here = os.path.dirname(os.path.abspath(__file__))
out = os.path.dirname(here)
CASES = {"f00": (0, 0), "f05": (5, 0), "f10": (10, 0), "f16": (16, 0), "f30w30": (30, 30), "f60w60": (60, 60),
         "f16sw16": (16, 0), "f05sw16": (5, 0)}  # *sw16: walls at 16 deg during shearing (frictional platens)


def read(path):
    lines = open(path).read().splitlines()
    com = {l[1:].split(":", 1)[0].strip(): l.split(":", 1)[1].strip() for l in lines if l.startswith("#") and ":" in l}
    rows = list(csv.DictReader(l for l in lines if not l.startswith("#")))
    return com, [{k: float(v) for k, v in r.items()} for r in rows]


def stage_names(com):
    return {int(a): b for a, b in (s.split("=", 1) for s in com["stages"].split())}


def smooth(x, y, h):
    return [sum(y[k] for k in range(len(x)) if abs(x[k] - x[i]) <= h / 2) /
            sum(1 for k in range(len(x)) if abs(x[k] - x[i]) <= h / 2) for i in range(len(x))]


def shear_summary(ts):
    com, rows = read(ts)
    names = stage_names(com)
    sh_idx = max(names)
    sh = [r for r in rows if int(r["stage"]) == sh_idx]
    e1 = [r["eps_1"] for r in sh]
    res = {"eps1_end": e1[-1] if e1 else 0}
    if len(sh) < 10:
        return res, com, rows, sh
    s1, s3 = smooth(e1, [r["sigma_1"] for r in sh], 0.005), smooth(e1, [r["sigma_3"] for r in sh], 0.005)
    l1, l3 = smooth(e1, [r["sigma_1_contact"] for r in sh], 0.005), smooth(e1, [r["sigma_3_contact"] for r in sh], 0.005)
    rw, rl = [a / b for a, b in zip(s1, s3)], [a / b for a, b in zip(l1, l3)]
    iw = max(range(len(rw)), key=lambda i: rw[i])
    il = max(range(len(rl)), key=lambda i: rl[i])
    end = [i for i in range(len(e1)) if e1[i] >= e1[-1] - 0.02]
    ev = [r["eps_v"] for r in sh]
    jv = max(range(len(ev)), key=lambda j: ev[j])
    res.update(peak_wall=rw[iw], eps1_peak_wall=e1[iw], peak_lw=rl[il], eps1_peak_lw=e1[il],
               residual_wall=sum(rw[i] for i in end) / len(end), eps_v_max=ev[jv], eps1_at_eps_v_max=e1[jv],
               eps_v_end=ev[-1], p_mean=sum(r["p"] for r in sh) / len(sh))
    return res, com, rows, sh


def elgp(path):
    com, rows = read(path)
    return rows


def bilinear(pts):
    """Apparent yield stress: two straight lines in (lg p, e) through the loading holds, split
    where the total squared error is least; the yield stress is where they cross."""
    x = [math.log10(p) for p, _ in pts]
    y = [e for _, e in pts]

    def line(xs, ys):
        n = len(xs); mx = sum(xs) / n; my = sum(ys) / n
        sxx = sum((a - mx) ** 2 for a in xs)
        b = sum((a - mx) * (c - my) for a, c in zip(xs, ys)) / sxx
        return my - b * mx, b, sum((c - (my - b * mx) - b * a) ** 2 for a, c in zip(xs, ys))
    best = None
    for k in range(2, len(x) - 1):
        a1, b1, r1 = line(x[:k], y[:k])
        a2, b2, r2 = line(x[k:], y[k:])
        if best is None or r1 + r2 < best[0]:
            best = (r1 + r2, a1, b1, a2, b2)
    _, a1, b1, a2, b2 = best
    xc = (a1 - a2) / (b2 - b1) if b2 != b1 else float("nan")
    return 10 ** xc, -b1, -b2


def cycles(rows, names):
    """Plastic part of the loading step before each unload-reload cycle: loading p_prev -> p_c
    loses de_load; unloading p_c -> p_u gives back de_u, so the elastic part of the loading step
    (linear contacts: e linear in p) is de_u (p_c - p_prev)/(p_c - p_u)."""
    out = []
    by = {names[int(r["stage"])]: r for r in rows}
    for nm in names.values():
        m = re.match(r"unload_(\d+)kPa_to_(\d+)kPa", nm)
        if not m:
            continue
        pc = int(m.group(1))
        loads = sorted(int(re.match(r"iso_(\d+)kPa", n).group(1)) for n in by if re.match(r"iso_(\d+)kPa$", n))
        prev = max(p for p in loads if p < pc)
        ec, eu, ep = by[f"iso_{pc}kPa"]["e"], by[nm]["e"], by[f"iso_{prev}kPa"]["e"]
        pcv, puv, ppv = by[f"iso_{pc}kPa"]["p"], by[nm]["p"], by[f"iso_{prev}kPa"]["p"]
        de_load = ep - ec
        de_el = (eu - ec) * (pcv - ppv) / (pcv - puv)
        rl = by.get(f"reload_{pc}kPa")
        out.append((pc, prev, de_load, de_el, (de_load - de_el) / de_load if de_load > 0 else float("nan"),
                    (rl["e"] - ec) if rl else float("nan")))
    return out


def cpu(run_dir):
    t = os.path.join(run_dir, "time.txt")
    if not os.path.exists(t):
        return float("nan")
    u, s, _ = open(t).read().split()
    return float(u) + float(s)


def main():
    root = sys.argv[1]
    commit = sys.argv[sys.argv.index("--commit") + 1] if "--commit" in sys.argv else ""
    os.makedirs(os.path.join(out, "runs", "prep"), exist_ok=True)
    table, elgp_rows, fig3_rows = [], [], []
    for d in sorted(glob.glob(os.path.join(root, "*_*_s*"))):
        m = re.match(r"(.+)_(\d+)_s(\d+)$", os.path.basename(d))
        case, disks, seed = m.group(1), int(m.group(2)), int(m.group(3))
        row = {"case": case, "prep_friction_deg": CASES[case][0], "prep_wall_friction_deg": CASES[case][1],
               "disks": disks, "seed": seed, "shear_wall_friction_deg": 16 if "sw16" in case else 0}
        sd, idir = f"{d}/shear_p50_{disks}", f"{d}/isotropic_{disks}"
        have_shear = os.path.exists(f"{sd}/shear_p50.final_packing.txt")
        have_iso = os.path.exists(f"{idir}/isotropic.final_packing.txt")
        if not (have_shear or have_iso):
            continue
        src = sd if have_shear else idir
        name = "shear_p50" if have_shear else "isotropic"
        com, rows = read(f"{src}/{name}.timeseries.csv")
        names = stage_names(com)
        holds = elgp(f"{src}/{name}.elgp.csv")
        prep_end = next(r for r in holds if names[int(r["stage"])] == "prep")
        h5 = next(r for r in holds if names[int(r["stage"])] == "iso_5kPa")
        prep_rows = [r for r in rows if int(r["stage"]) == 0]
        row.update(e_prep_end=prep_end["e"], prep_steps=int(prep_end["step"]), p_prep_end_kPa=prep_end["p"] / 1e3,
                   e0_5kPa=h5["e"], Z_5kPa=h5["coordination"], hold5_steps=int(h5["step"] - prep_end["step"]))
        tag = f"{case}_{disks}_s{seed}"
        if have_shear:
            res, com, rows, sh = shear_summary(f"{sd}/shear_p50.timeseries.csv")
            row.update(res)
            row["cpu_s_shear_run"] = cpu(sd)
            cols = list(sh[0].keys())
            with open(os.path.join(out, "runs", "prep", f"{tag}.shear.csv"), "w") as f:
                f.write(f"# shear stage of {sd}/shear_p50.timeseries.csv (6 significant digits); microplast-dem {com.get('program', '')}\n")
                f.write(",".join(cols) + "\n")
                for r in sh:
                    f.write(",".join("%.6g" % r[c] for c in cols) + "\n")
            if disks == 1500:
                e1 = [r["eps_1"] for r in sh]
                s1, s3 = smooth(e1, [r["sigma_1"] for r in sh], 0.005), smooth(e1, [r["sigma_3"] for r in sh], 0.005)
                for r, a, b in zip(sh, s1, s3):
                    fig3_rows.append((tag, r["eps_1"], a / b, r["eps_v"]))
        if have_iso:
            icom, irows = read(f"{idir}/isotropic.timeseries.csv")
            inames = stage_names(icom)
            ih = elgp(f"{idir}/isotropic.elgp.csv")
            load = [(r["p"], r["e"]) for r in ih if re.match(r"iso_\d+kPa$", inames[int(r["stage"])])]
            py, s_lo, s_hi = bilinear(load)
            # the same construction on a linear elastic e - p law (constant K) at the same p: its
            # "knee" comes from the log axis alone (independent of K)
            py_el, _, _ = bilinear([(p, -p) for p, _ in load])
            row.update(e_1MPa=load[-1][1], yield_bilinear_kPa=py / 1e3, yield_bilinear_linear_elastic_kPa=py_el / 1e3,
                       slope_below=s_lo, slope_above=s_hi, cpu_s_iso_run=cpu(idir))
            for pc, prev, dl, de, frac, gap in cycles(ih, inames):
                row[f"plastic_fraction_{prev}_{pc}kPa"] = frac
                row[f"reload_gap_{pc}kPa"] = gap
            with open(os.path.join(out, "runs", "prep", f"{tag}.elgp.csv"), "w") as f:
                f.write(f"# hold ends of {idir}/isotropic.elgp.csv with stage names\np,e,coordination,stage\n")
                for r in ih:
                    f.write("%.8g,%.10g,%.6g,%s\n" % (r["p"], r["e"], r["coordination"], inames[int(r["stage"])]))
            if disks == 1500:
                for r in ih:
                    elgp_rows.append((tag, r["p"] / 1e3, r["e"], inames[int(r["stage"])]))
        row["commit"] = commit
        table.append(row)
    cols = ["case", "prep_friction_deg", "prep_wall_friction_deg", "shear_wall_friction_deg", "disks", "seed", "prep_steps", "p_prep_end_kPa",
            "e_prep_end", "e0_5kPa", "Z_5kPa", "hold5_steps", "e_1MPa", "yield_bilinear_kPa", "yield_bilinear_linear_elastic_kPa", "slope_below",
            "slope_above", "plastic_fraction_50_100kPa", "plastic_fraction_200_400kPa",
            "plastic_fraction_700_1000kPa", "reload_gap_1000kPa", "peak_wall", "eps1_peak_wall", "peak_lw",
            "eps1_peak_lw", "residual_wall", "eps_v_max", "eps1_at_eps_v_max", "eps_v_end", "eps1_end", "p_mean",
            "cpu_s_shear_run", "cpu_s_iso_run", "commit"]
    fmt = lambda v: "" if v is None else ("%.5g" % v if isinstance(v, float) else str(v))
    with open(os.path.join(out, "prep.csv"), "w") as f:
        f.write("# preparation study: docs/dem_studies/prep/analyze.py (docs/dem.md, Preparation); strains as fractions, "
                "stresses kPa; peak = max of mean sigma1 / mean sigma3 over a centred 0.5 % eps1 window\n")
        f.write(",".join(cols) + "\n")
        for r in table:
            f.write(",".join(fmt(r.get(c)) for c in cols) + "\n")
    with open(os.path.join(out, "prep_elgp.csv"), "w") as f:
        f.write("run,p_kPa,e,stage\n")
        for t in elgp_rows:
            f.write("%s,%.6g,%.8f,%s\n" % t)
    with open(os.path.join(out, "prep_fig3.csv"), "w") as f:
        f.write("run,eps_1,stress_ratio_wall_0.5pct,eps_v\n")
        for t in fig3_rows:
            f.write("%s,%.6g,%.5g,%.6g\n" % t)
    plot(table, elgp_rows, fig3_rows)
    for r in table:
        print({k: (round(v, 4) if isinstance(v, float) else v) for k, v in r.items()
               if k in ("case", "disks", "seed", "e_prep_end", "e0_5kPa", "Z_5kPa", "peak_wall", "peak_lw",
                        "eps_v_max", "eps_v_end", "yield_bilinear_kPa", "plastic_fraction_700_1000kPa")})


def plot(table, elgp_rows, fig3_rows):
    dat = os.path.join(out, "prep_points.dat")
    with open(dat, "w") as f:
        for r in table:
            if "peak_wall" in r or "e0_5kPa" in r:
                f.write("%g %g %g %s %d\n" % (r["prep_friction_deg"], r["e0_5kPa"], r.get("peak_wall", float("nan")),
                                              r["case"], r["disks"]))
    runs = sorted({t[0] for t in elgp_rows})
    runs3 = sorted({t[0] for t in fig3_rows if t[0].endswith("_s1")})  # seed 1 of every case (readability)
    gp = os.path.join(out, "prep.gp")
    with open(gp, "w") as f:
        f.write(f"""set terminal pngcairo size 1500,1000 font ',11'
set output '{out}/prep.png'
set termoption noenhanced
set multiplot layout 2,2 title 'Preparation study (walls, Table 1, working friction 16 deg from the 5 kPa hold on)'
set grid
set key bottom right
set xlabel 'preparation friction angle [deg] (30, 60: walls as frictional as the disks)'
set ylabel 'e0 at p = 5 kPa'
set arrow 1 from graph 0, first 0.2685 to graph 1, first 0.2685 nohead dt 2 lc rgb 'red'
set label 1 'paper e0 = 0.2685' at graph 0.02, first 0.2695 tc rgb 'red'
plot '{dat}' u 1:($5==1500?$2:1/0) w p pt 7 ps 1.5 t '1500 disks', '' u 1:($5==500?$2:1/0) w p pt 6 ps 1.2 t '500 disks (seeds)'
unset arrow 1; unset label 1
set xlabel 'e0 at p = 5 kPa'
set ylabel 'peak sigma_1/sigma_3 at p = 50 kPa (walls, 0.5 % window)'
set arrow 2 from graph 0, first 2.2 to graph 1, first 2.2 nohead dt 2 lc rgb 'red'
set arrow 3 from first 0.2685, graph 0 to first 0.2685, graph 1 nohead dt 2 lc rgb 'red'
set yrange [1.5:2.5]
set object 1 rect from graph 0, first 2.05 to graph 1, first 2.35 fc rgb '#ffe0e0' fs solid 0.3 noborder behind
plot '{dat}' u 2:($5==1500?$3:1/0):4 w labels point pt 7 offset 1,0.6 t '1500 disks', '' u 2:($5==500?$3:1/0) w p pt 6 ps 1.2 t '500 disks (seeds)'
unset arrow 2; unset arrow 3; unset object 1
set yrange [*:*]
set datafile separator ','
set logscale x
set xlabel 'p [kPa]'
set xrange [3:2000]
set ylabel 'void ratio e (hold ends, 1500 disks)'
set key outside right
plot """ + ", ".join(f"'{out}/prep_elgp.csv' u ((strcol(1) eq '{r}' && strcol(4) ne 'prep') ? $2 : 1/0):3 w lp pt 7 ps 0.7 t '{r}'" for r in runs) + f"""
unset logscale x
set xrange [*:*]
set yrange [1.2:2.4]
set xlabel 'eps_1'
set ylabel 'sigma_1/sigma_3 (0.5 % window), 1500 disks, p = 50 kPa'
set key outside right
plot """ + ", ".join(f"'{out}/prep_fig3.csv' u ((strcol(1) eq '{r}') ? $2 : 1/0):3 w l lw 2 t '{r}'" for r in runs3) + """, 2.2 dt 2 lc rgb 'red' t 'paper peak'
unset multiplot
""")
    subprocess.run(["gnuplot", gp], check=False)


if __name__ == "__main__":
    main()
