#!/usr/bin/env python3
"""kappa and n against the time step and the loading rate (issue 7, DEM part): one row per case
of run_campaign.sh in dt_rate_fits.csv, and dt_rate_fits.png.

  python3 docs/dem_studies/dt_rate/analyze.py --build BUILD --runs RUN_ROOT --work DIR \
      --commit COMMIT [--out docs/dem_studies/dt_rate/dt_rate_fits.csv]

BUILD is the calibration-ON build of the snapshot (microplast-dem, microplast-calibrate).
Per case (RUN_ROOT/<case>/{isotropic,shear_p50}_1500/):
  * fit A (the brief's): calibration/analysis/regenerate_default.sh --build BUILD --dry-run
    --dem-dir RUN_ROOT/<case> --work DIR/<case> --disks 1500 (eq. (7) from the start at the
    shear pressure, 50 kPa, over the whole range; eq. (8) from the 50 kPa snapshots; h_N from
    shear), kappa, n, a, b and their 95 % intervals read from DIR/<case>/out/calibration.json;
  * fit B (session 3's per-case method, docs/dem_studies/fits/fit_cases.py, the method behind
    docs/dem_studies/fits/fits.csv): eq. (7) from starts 50/100/200 kPa, (p_x - p)/p <= 4,
    h_N from the isotropic branch;
  * the peak of sigma_1/sigma_3 of the shear stage (walls): mean sigma_1 / mean sigma_3 over the trailing
    0.5 % of eps_1 (the criterion of the program's `peak` snapshot, peak_window 0.005) and the
    largest row; e0 at the end of the 5 kPa hold of the isotropic run, e at the start of
    shearing; the mean inertial number of the shear stage;
  * the time step, the stability limit the program reports (it refuses dt_factor 0.26 and
    names the limit), and the CPU and wall seconds of the two runs (time.txt, nice -n 10 on a
    shared 2-core machine: CPU seconds are the steadier figure).
"""
import argparse, bisect, csv, json, math, os, re, subprocess, sys, tempfile

CASES = [  # label, dt_factor, shear inertial number
    ("dt0.05", 0.05, 1e-3), ("dt0.1", 0.1, 1e-3), ("dt0.2", 0.2, 1e-3), ("I3e-4", 0.1, 3e-4), ("I3e-3", 0.1, 3e-3),
    ("pk_dt0.05", 0.05, 1e-3), ("pk_dt0.1", 0.1, 1e-3), ("pk_dt0.2", 0.2, 1e-3)]
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))


def read_series(path):
    stages, rows, cols = {}, [], None
    for line in open(path):
        if line.startswith("#"):
            if line.startswith("# stages:"):
                stages = {s.split("=", 1)[1]: int(s.split("=", 1)[0]) for s in line.split(":", 1)[1].split()}
            continue
        if cols is None:
            cols = line.strip().split(",")
            continue
        rows.append([float(v) for v in line.split(",")])
    return stages, {c: [r[i] for r in rows] for i, c in enumerate(cols)}


def stage_rows(series, name):
    stages, s = series
    k = stages[name]
    idx = [i for i, v in enumerate(s["stage"]) if v == k]
    return {c: [v[i] for i in idx] for c, v in s.items()}


def peak(shear, window=0.005):
    """The program's peak criterion (Runner::peak_window_ratio): mean sigma_1 / mean sigma_3 of
    the shear rows with eps_1 >= eps_1,now - window, once the rows reach back over a whole
    window; its largest value, its eps_1, and the largest row ratio."""
    e, s1, s3 = shear["eps_1"], shear["sigma_1"], shear["sigma_3"]
    best, at = -1.0, float("nan")
    for i in range(len(e)):
        j = bisect.bisect_left(e, e[i] - window)  # first row inside the window
        if j == 0:
            continue  # not yet a whole window behind this row
        m = sum(s1[j:i + 1]) / sum(s3[j:i + 1])
        if m > best:
            best, at = m, e[i]
    return best, at, max(shear["stress_ratio"])


def stability_limit(dem, scenario):
    """The largest stable dt the program reports: it refuses dt_factor 0.26 naming the limit."""
    j = json.load(open(scenario))
    j["numerics"]["dt_factor"] = 0.26
    with tempfile.TemporaryDirectory() as d:
        f = os.path.join(d, "probe.json")
        json.dump(j, open(f, "w"))
        r = subprocess.run([dem, "--scenario", f, "--n-particles", "1500", "--seed", "1", "--output", d,
                            "--no-vtu", "--no-progress", "--stop-after-steps", "1"], capture_output=True, text=True)
    m = re.search(r"dt_c = 2 sqrt\(m/k_n\) = ([0-9.e+-]+) s\) exceeds the stability limit ([0-9.e+-]+) s of the (\w+) "
                  r"dashpot scheme \(set by the ([^)]*)\)", r.stderr)
    if not m:
        raise SystemExit("the DEM program did not report its stability limit at dt_factor 0.26: " + r.stderr)
    return float(m.group(1)), float(m.group(2)), m.group(3), m.group(4)


def times(d):
    u, s, w = open(os.path.join(d, "time.txt")).read().split()
    return float(u) + float(s), float(w)


def ci(node, key):
    v = node.get(key, {})
    lo, hi = (v.get("ci95") or [None, None])
    return v.get("value"), lo, hi


def fit_a(build, dem_dir, work, disks=1500):
    os.makedirs(os.path.dirname(work), exist_ok=True)
    log = work + ".log"
    with open(log, "w") as f:
        r = subprocess.run([os.path.join(ROOT, "calibration/analysis/regenerate_default.sh"), "--build", build,
                            "--dry-run", "--dem-dir", dem_dir, "--work", work, "--disks", str(disks)],
                           stdout=f, stderr=subprocess.STDOUT)
    cal = os.path.join(work, "out", "calibration.json")
    if r.returncode != 0 or not os.path.exists(cal):
        return {"status": "failed: see " + log}
    f = json.load(open(cal))["fits"]
    out = {"status": "ok"}
    out["a"], out["a_lo"], out["a_hi"] = ci(f["eq7"], "a")
    out["n"], out["n_lo"], out["n_hi"] = ci(f["eq7"], "n")
    out["b"], out["b_lo"], out["b_hi"] = ci(f["eq8"], "b_total")
    out["kappa"], out["kappa_lo"], out["kappa_hi"] = ci(f["kappa"], "total")
    out["eq7_points"], out["eq7_x_max"] = f["eq7"]["n_points"], f["eq7"]["x_max"]
    out["dem_peak_q_over_p"] = f["kappa"]["dem_peak_q_over_p"]
    return out


def fit_b(build, runs, work, labels=None):
    """Session 3's method for every case at once (fit_cases.py as a user), read back from its CSV."""
    tag = "fit_cases" if labels is None else "fit_cases_seeds"
    out = os.path.join(work, tag, "fits.csv")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    done = lambda c: os.path.exists(os.path.join(runs, c, "shear_p50_1500", "shear_p50.final_packing.txt"))
    # fit_cases.py labels are <disks>_<preparation>_<seed>: the case stands in the middle ('_' -> '+')
    labels = labels or [c for c, _, _ in CASES]
    specs = [f"1500_{c.replace('_', '+')}_s1:{os.path.join(runs, c)}:1500:1" for c in labels if done(c)]
    subprocess.run([sys.executable, os.path.join(ROOT, "docs/dem_studies/fits/fit_cases.py"), "--cal",
                    os.path.join(build, "calibration/analysis/microplast-calibrate"), "--work",
                    os.path.join(work, tag), "--out", out] + specs, check=True, stdout=subprocess.DEVNULL)
    rows = list(csv.DictReader(l for l in open(out) if not l.startswith("#")))
    num = lambda v: float(v) if v not in ("", None) else None
    return {r["case"].split("_")[1].replace("+", "_"): {"a": num(r["eq7_a"]), "n": num(r["eq7_n"]), "n_lo": num(r["eq7_n_lo"]), "n_hi": num(r["eq7_n_hi"]),
                        "kappa": num(r["kappa"]), "kappa_lo": num(r["kappa_lo"]), "kappa_hi": num(r["kappa_hi"]),
                        "status": r["fit_status"]} for r in rows}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--runs", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--commit", required=True)
    ap.add_argument("--out", default=os.path.join(HERE, "dt_rate_fits.csv"))
    ap.add_argument("--scenarios", default=os.path.join(HERE, "scenarios"),
                    help="the campaign's scenario files (make_scenarios.py OUT_DIR)")
    a = ap.parse_args()
    build, runs = os.path.abspath(a.build), os.path.abspath(a.runs)
    dem = os.path.join(build, "calibration/dem/microplast-dem")
    dtc, dt_lim, scheme, governing = stability_limit(dem, os.path.join(a.scenarios, "dt0.1_isotropic.json"))
    b_fits = fit_b(build, runs, os.path.abspath(a.work))
    cols = ["case", "dt_factor", "dt_s", "dt_over_stability_limit", "inertial_number_target", "inertial_number_mean",
            "e0_5kPa", "e_shear_start", "peak_ratio", "eps1_at_peak", "peak_ratio_row_max", "calib_peak_ratio",
            "kappa", "kappa_lo", "kappa_hi", "n", "n_lo", "n_hi", "a", "a_lo", "a_hi", "b_total", "b_lo", "b_hi",
            "eq7_points", "eq7_x_max", "fit_status",
            "kappa_B", "kappa_B_lo", "kappa_B_hi", "n_B", "n_B_lo", "n_B_hi", "fit_B_status",
            "iso_cpu_s", "iso_wall_s", "shear_cpu_s", "shear_wall_s", "cpu_s", "wall_s"]
    rows = []
    for label, f, inertial in CASES:
        d = os.path.join(runs, label)
        if not os.path.exists(os.path.join(d, "shear_p50_1500", "shear_p50.final_packing.txt")):
            print(f"{label}: not run (yet)", file=sys.stderr)
            continue
        iso = read_series(os.path.join(d, "isotropic_1500", "isotropic.timeseries.csv"))
        sh = read_series(os.path.join(d, "shear_p50_1500", "shear_p50.timeseries.csv"))
        shear = stage_rows(sh, "shear")
        e0 = stage_rows(iso, "iso_5kPa")["e"][-1]
        pk, at, rmax = peak(shear)
        fa = fit_a(build, d, os.path.join(os.path.abspath(a.work), label))
        fb = b_fits.get(label, {})
        ic, iw = times(os.path.join(d, "isotropic_1500"))
        scpu, sw = times(os.path.join(d, "shear_p50_1500"))
        x = fa.get("dem_peak_q_over_p")
        row = {"case": label, "dt_factor": f, "dt_s": f * dtc, "dt_over_stability_limit": f * dtc / dt_lim,
               "inertial_number_target": inertial,
               "inertial_number_mean": sum(shear["inertial_number"]) / len(shear["inertial_number"]),
               "e0_5kPa": e0, "e_shear_start": shear["e"][0], "peak_ratio": pk, "eps1_at_peak": at,
               "peak_ratio_row_max": rmax, "calib_peak_ratio": (2 + x) / (2 - x) if x is not None else None,
               "kappa": fa.get("kappa"), "kappa_lo": fa.get("kappa_lo"), "kappa_hi": fa.get("kappa_hi"),
               "n": fa.get("n"), "n_lo": fa.get("n_lo"), "n_hi": fa.get("n_hi"), "a": fa.get("a"),
               "a_lo": fa.get("a_lo"), "a_hi": fa.get("a_hi"), "b_total": fa.get("b"), "b_lo": fa.get("b_lo"),
               "b_hi": fa.get("b_hi"), "eq7_points": fa.get("eq7_points"), "eq7_x_max": fa.get("eq7_x_max"),
               "fit_status": fa["status"],
               "kappa_B": fb.get("kappa"), "kappa_B_lo": fb.get("kappa_lo"), "kappa_B_hi": fb.get("kappa_hi"),
               "n_B": fb.get("n"), "n_B_lo": fb.get("n_lo"), "n_B_hi": fb.get("n_hi"),
               "fit_B_status": (fb.get("status") or "").split(" [")[0][:60],
               "iso_cpu_s": ic, "iso_wall_s": iw, "shear_cpu_s": scpu, "shear_wall_s": sw,
               # the rate cases share the isotropic run of dt0.1: their cost is iso + own shear run
               "cpu_s": ic + scpu, "wall_s": iw + sw}
        rows.append(row)
        print(f"{label}: peak {pk:.3f} (eps1 {at:.4f}), kappa {row['kappa']}, n {row['n']}, kappa_B {row['kappa_B']}, "
              f"n_B {row['n_B']}, cpu {ic:.1f}+{scpu:.1f} s", flush=True)
    fmt = lambda v: "" if v is None else (f"{v:.6g}" if isinstance(v, float) else str(v))
    with open(a.out + ".tmp", "w") as o:
        o.write(f"# made_with: microplast-dem and microplast-calibrate built from a snapshot of {a.commit} "
                f"(git archive {a.commit}; the preparation of that commit's presets: session 4 16 deg, session 5 on 30 deg with 30 deg walls, then 16 deg; threads 1); "
                "docs/dem_studies/dt_rate/run_campaign.sh + analyze.py\n")
        o.write(f"# specimen: 1500 disks, seed 1, walls; constant p = 50 kPa shearing to eps_1 = 10 %; "
                f"dt_c = 2 sqrt(m_small/k_n) = {dtc:.6g} s; stability limit reported by the program: "
                f"{dt_lim:.6g} s = {dt_lim / dtc:.4f} dt_c ({scheme} dashpots, set by the {governing})\n")
        o.write("# peak_ratio: largest mean sigma_1 / mean sigma_3 (walls) over the trailing 0.5 % of eps_1 in shearing (the criterion of the program's peak snapshot); "
                "calib_peak_ratio: (2 + x)/(2 - x) of microplast-calibrate's dem_peak_q_over_p x\n")
        o.write("# kappa, n, a, b_total (fit A): regenerate_default.sh --dry-run (eq. 7 from the 50 kPa start, "
                "whole range; eq. 8 total normalisation); *_lo, *_hi: 95 % intervals; "
                "kappa_B, n_B (fit B): docs/dem_studies/fits/fit_cases.py (starts 50/100/200 kPa, x <= 4)\n")
        o.write("# pk_dt*: the same specimen for every dt (isotropic run from the end of dt0.1's 5 kPa hold, shear run from the end of its 50 kPa hold; no preparation in their cost); cpu_s, wall_s: isotropic + shear run (the I cases share the isotropic run of dt0.1); "
                "nice -n 10 on a shared 2-core machine (load 3-6): wall seconds are load-dependent\n")
        o.write(",".join(cols) + "\n")
        for r in rows:
            o.write(",".join(fmt(r[c]) for c in cols) + "\n")
    os.replace(a.out + ".tmp", a.out)
    plot(a.out, rows)
    seeds(build, runs, os.path.abspath(a.work), a.commit, os.path.join(os.path.dirname(a.out), "dt_rate_eq7_seeds.csv"))


def seeds(build, runs, work, commit, out):
    """Eq. (7) a, n against dt on one specimen for seeds 1-3 (the isotropic runs pk_dt* and
    s<k>_pk_dt*, from the end of the 5 kPa hold of a 0.1 dt_c run of that seed)."""
    labels = [(k, f, (f"s{k}_" if k > 1 else "") + f"pk_dt{f:g}") for k in (1, 2, 3) for f in (0.05, 0.1, 0.2)]
    labels = [x for x in labels if os.path.exists(os.path.join(runs, x[2], "isotropic_1500", "isotropic.final_packing.txt"))]
    fb = fit_b(build, runs, work, [c for _, _, c in labels])
    cols = ["seed", "dt_factor", "case", "e0_5kPa", "a", "a_lo", "a_hi", "n", "n_lo", "n_hi", "eq7_points", "a_B", "n_B",
            "n_B_lo", "n_B_hi", "iso_cpu_s", "iso_wall_s"]
    rows = []
    for k, f, c in labels:
        d = os.path.join(runs, c)
        iso = read_series(os.path.join(d, "isotropic_1500", "isotropic.timeseries.csv"))
        fa = fit_a(build, d, os.path.join(work, c))
        b = fb.get(c, {})
        cpu, wall = times(os.path.join(d, "isotropic_1500"))
        rows.append([k, f, c, stage_rows(iso, "iso_5kPa")["e"][-1], fa.get("a"), fa.get("a_lo"), fa.get("a_hi"),
                     fa.get("n"), fa.get("n_lo"), fa.get("n_hi"), fa.get("eq7_points"), b.get("a"), b.get("n"),
                     b.get("n_lo"), b.get("n_hi"), cpu, wall])
        print(f"seed {k} dt {f}: a {fa.get('a')}, n {fa.get('n')} [{fa.get('n_lo')}, {fa.get('n_hi')}], n_B {b.get('n')}")
    fmt = lambda v: "" if v is None else (f"{v:.6g}" if isinstance(v, float) else str(v))
    with open(out + ".tmp", "w") as o:
        others = ("seeds 2, 3: from the 5 kPa hold of that seed's 0.1 dt_c isotropic run RUNS/s<k>_dt0.1 (session 4: the runs "
                  "1500_f16_s2, _s3 of session 3, a4cafeb, whose code gives the bytes of 09df7b4 for seed 1; session 7: the RVE "
                  "study's rve_s7 runs of the same binary)") if any(k > 1 for k, _, _ in labels) \
            else "seed 1 only (no s2_pk_dt*, s3_pk_dt* runs in this campaign)"
        o.write(f"# made_with: microplast-dem and microplast-calibrate of the snapshot of {commit} (run_campaign.sh, analyze.py); "
                f"{others}\n")
        o.write("# eq. (7) on one specimen per seed: isotropic runs at dt_factor 0.05 / 0.1 / 0.2 from the end of that seed's "
                "5 kPa hold (positions only); a, n (fit A, regenerate_default.sh --dry-run: start 50 kPa, whole range) "
                "with 95 % intervals; a_B, n_B (fit B, fit_cases.py: starts 50/100/200 kPa, x <= 4)\n")
        o.write(",".join(cols) + "\n")
        for r in rows:
            o.write(",".join(fmt(v) for v in r) + "\n")
    os.replace(out + ".tmp", out)
    base = os.path.splitext(out)[0]
    with open(base + ".gp", "w") as f:  # n against dt per seed, both fits (columns of the CSV)
        f.write(f"""set terminal pngcairo size 1300,560 font ',11'
set output '{os.path.basename(base)}.png.tmp'
set termoption noenhanced
set datafile separator ','
set multiplot layout 1,2 title 'eq. (7) n against the time step on one specimen per seed (1500 disks; isotropic runs from the 5 kPa hold)'
set logscale x
set xrange [0.04:0.25]
set xtics (0.05, 0.1, 0.2)
set grid
set key top left font ',9'
set xlabel 'dt / dt_c'
set ylabel 'n'
set title 'fit A (regenerate_default.sh), 95 % intervals'
plot for [k=1:3] '{os.path.basename(out)}' u ($1==k?$2*(0.97+0.03*k):1/0):8:9:10 w yerrorlines pt 6+k t sprintf('seed %d', k), 0.6 dt 3 lc rgb 'red' t 'paper 0.6'
set title 'fit B (fit_cases.py), 95 % intervals'
plot for [k=1:3] '{os.path.basename(out)}' u ($1==k?$2*(0.97+0.03*k):1/0):13:14:15 w yerrorlines pt 6+k t sprintf('seed %d', k), 0.6 dt 3 lc rgb 'red' t 'paper 0.6'
unset multiplot
""")
    subprocess.run(["gnuplot", os.path.basename(base) + ".gp"], check=True, cwd=os.path.dirname(base) or ".")
    os.replace(base + ".png.tmp", base + ".png")


def plot(out, rows):
    base = os.path.splitext(out)[0]
    dat = base + "_plot.dat"
    g = lambda v: "nan" if v is None else "%.6g" % v
    lines = []  # (set, x, text): sorted so that each set's line runs along x
    for r in rows:
        c = r["case"]
        for s, x in ((0, r["dt_factor"]), (1, r["inertial_number_target"]), (2, r["dt_factor"])):
            if not ((s == 0 and c.startswith("dt")) or (s == 1 and c in ("I3e-4", "dt0.1", "I3e-3"))
                    or (s == 2 and c.startswith("pk_"))):
                continue
            lines.append((s, x, " ".join([str(s), g(x)] + [g(r[k]) for k in (
                "peak_ratio", "calib_peak_ratio", "kappa", "kappa_lo", "kappa_hi", "n", "n_lo", "n_hi", "kappa_B",
                "kappa_B_lo", "kappa_B_hi", "n_B", "n_B_lo", "n_B_hi", "e0_5kPa", "e_shear_start", "cpu_s",
                "wall_s", "shear_cpu_s", "shear_wall_s")])))
    with open(dat, "w") as f:
        f.write("# set(0 dt, 1 rate, 2 dt on one specimen) x peak_ratio calib_peak kappa lo hi n lo hi kappaB lo hi "
                "nB lo hi e0 e_start cpu wall shear_cpu shear_wall\n")
        for s, x, text in sorted(lines):
            f.write(text + "\n")
    gp = base + ".gp"
    dat, png = os.path.basename(dat), os.path.basename(base) + ".png"  # the script redraws from its folder
    panels = []
    for s, xl, xr in ((0, "dt / dt_c (I = 1e-3)", "[0.035:0.28]"),
                      (1, "inertial number I of shearing (dt = 0.1 dt_c)", "[2e-4:4.5e-3]")):
        sel, selB = f"($1=={s}?$2:1/0)", f"($1=={s}?$2*1.06:1/0)"
        # top row: the cases rerun from the generated gas (filled) and on one specimen (open, set 2)
        pk, pkB = "($1==2?$2*0.97:1/0)", "($1==2?$2*1.03:1/0)"
        one = (lambda cols, title, style: f", '' u {pk}:{cols} w {style} pt 4 dt 4 lc rgb '#2ca02c' t '{title}'") if s == 0 \
            else (lambda cols, title, style: "")
        lim = ("\nset arrow from 0.2566, graph 0 to 0.2566, graph 1 nohead dt 3 lc rgb 'black'"
               "\nset label 'stability limit' at 0.25, graph 0.5 right font ',9'") if s == 0 else ""
        panels.append(f"""set xlabel '{xl}'
set xrange {xr}
unset arrow; unset label{lim}
set ylabel 'peak sigma_1/sigma_3 (walls, 0.5 % window)'
plot '{dat}' u {sel}:3 w linespoints pt 7 ps 1.3 t 'peak of the shear run'{one("3", "same specimen for every dt", "linespoints")}
unset arrow; unset label
set ylabel 'kappa = a/b (total normalisation)'
plot '{dat}' u {sel}:5:6:7 w yerrorlines pt 7 ps 1.3 t 'fit A (regenerate_default.sh)', '' u {selB}:11:12:13 w yerrorlines pt 6 dt 2 t 'fit B (fit_cases.py, starts 50/100/200)'{one("5:6:7", "fit A, same specimen", "yerrorlines")}, 0.813 dt 3 lc rgb 'red' t 'paper 0.813'
set ylabel 'n of eqs. (7), (10)'
plot '{dat}' u {sel}:8:9:10 w yerrorlines pt 7 ps 1.3 t 'fit A', '' u {selB}:14:15:16 w yerrorlines pt 6 dt 2 t 'fit B'{one("8:9:10", "fit A, same specimen", "yerrorlines")}, 0.6 dt 3 lc rgb 'red' t 'paper 0.6'
set ylabel 'void ratio'
plot '{dat}' u {sel}:17 w linespoints pt 7 t 'e0 at 5 kPa', '' u {sel}:18 w linespoints pt 5 t 'e at the start of shearing (50 kPa)'{one("18", "e at 50 kPa, same specimen", "linespoints")}
set ylabel 'seconds'
set logscale y
plot '{dat}' u {sel}:19 w linespoints pt 7 t 'CPU, isotropic + shear run', '' u {sel}:20 w linespoints pt 6 dt 2 t 'wall (nice 10, loaded)', '' u {sel}:21 w linespoints pt 5 t 'CPU, shear run'{one("19", "CPU, same specimen (no preparation)", "linespoints")}
unset logscale y
""")
    with open(gp, "w") as f:
        f.write(f"""set terminal pngcairo size 2500,1000 font ',11'
set output '{png}.tmp'
set termoption noenhanced
set multiplot layout 2,5 title 'DEM, 1500 disks, seed 1, p = 50 kPa: peak, kappa and n (95 % intervals), void ratio and cost against the time step (top) and the loading rate (bottom)'
set grid
set key top left font ',9'
set logscale x
set format x '%g'
{panels[0]}{panels[1]}unset multiplot
""")
    subprocess.run(["gnuplot", os.path.basename(gp)], check=True, cwd=os.path.dirname(gp) or ".")
    os.replace(base + ".png.tmp", base + ".png")


if __name__ == "__main__":
    main()
