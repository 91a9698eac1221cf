#!/usr/bin/env python3
"""kappa and n per DEM case (issue 7, DEM part): eq. (7) a, n and eq. (8) b, kappa = a/b
fitted by `microplast-calibrate run` (as a user) on each case's isotropic run and its
constant-p 50 kPa run. The manifest is the one of calibration/analysis/regenerate_default.sh
(`--dry-run --dem-dir DEM_DIR --disks N --work W/regenerate`: its data discovery, stage lists,
snapshot order and network entries), with the per-case settings of this study applied on top
(the only lines this script adds to it):
  eq. (7): starts 50, 100, 200 kPa on the isotropic run's loading hold ends, common window
           (p_x - p)/p <= 4 (the embedded calibration's choice, docs/calibration.md);
  eq. (8): the snapshots of the p = 50 kPa shear run only (regenerate_default.sh takes every
           shear_p<kPa>_<N> it finds), total normalisation, contact stress;
  h_N from the isotropic branch (hardening_source "isotropic"; kappa and n do not depend on it);
  the case's seed.

  python3 docs/dem_studies/fits/fit_cases.py --cal BUILD/calibration/analysis/microplast-calibrate \
      --work DIR --out docs/dem_studies/fits/fits.csv  LABEL:DEM_DIR:DISKS:SEED[:NOTE] ...
DEM_DIR holds isotropic_<DISKS>/isotropic.timeseries.csv (+ snapshots) and
shear_p50_<DISKS>/shear_p50.timeseries.csv (+ snapshots), the layout of
calibration/data/dem and of docs/dem_studies/prep/run_campaign.sh.
"""
import argparse, json, os, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
REGENERATE = os.path.join(ROOT, "calibration", "analysis", "regenerate_default.sh")


def manifest(cal, dem, disks, seed, work):
    """regenerate_default.sh's manifest of DEM_DIR (written to work/inputs/manifest.json by its
    --dry-run, paths relative to that folder), with this study's per-case settings."""
    build = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(cal))))
    r = subprocess.run(["bash", REGENERATE, "--dry-run", "--build", build, "--dem-dir", dem, "--disks", str(disks),
                        "--work", work], capture_output=True, text=True)
    open(os.path.join(work, "regenerate.log"), "w").write(r.stdout + r.stderr)
    inp = os.path.join(work, "inputs")
    if not os.path.exists(os.path.join(inp, "manifest.json")):
        raise SystemExit(f"regenerate_default.sh --dry-run wrote no manifest for {dem} (log: {work}/regenerate.log)")
    m = json.load(open(os.path.join(inp, "manifest.json")))
    m["seed"] = seed
    m["eq7_adopted_starts"] = [50e3, 100e3, 200e3]
    m["eq7_x_max"] = 4.0
    # h_N from the isotropic branch: a dense specimen does not contract at the start of
    # shearing, and the shear-based h_N (the embedded default's) is then negative and the
    # whole file refused; kappa and n do not depend on h_N
    m["hardening_source"] = "isotropic"
    m["shear"] = [x for x in m["shear"] if os.path.basename(x["series"]) == "shear_p50.timeseries.csv"]
    if not m["shear"]:
        raise SystemExit(f"{dem}: no shear_p50_{disks} run with snapshots")
    m["scenario"] = f"{disks} disks, seed {seed}, {dem}"
    m.pop("notes", None)
    return inp, m


def dem_cpu(dem, disks):
    """CPU seconds of the two DEM runs (time.txt of run_campaign.sh: user sys wall)."""
    tot = 0.0
    for run in ("isotropic", "shear_p50"):
        t = f"{dem}/{run}_{disks}/time.txt"
        if not os.path.exists(t):
            return None
        u, sy, _ = open(t).read().split()
        tot += float(u) + float(sy)
    return round(tot, 1)


def val(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cal", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("cases", nargs="+")
    a = ap.parse_args()
    cols = ["case", "disks", "seed", "eq7_a", "eq7_a_lo", "eq7_a_hi", "eq7_n", "eq7_n_lo", "eq7_n_hi", "eq7_r2",
            "eq7_points", "eq8_b_total", "eq8_b_lo", "eq8_b_hi", "eq8_r2", "eq8_points", "kappa", "kappa_lo",
            "kappa_hi", "dem_peak_q_over_p", "fit_status", "fit_wall_s", "dem_cpu_s", "note"]
    rows = []
    for spec in a.cases:
        parts = spec.split(":")
        label, dem, disks, seed = parts[0], os.path.abspath(parts[1]), int(parts[2]), int(parts[3])
        note = parts[4] if len(parts) > 4 else ""
        w = os.path.join(a.work, label)
        os.makedirs(w, exist_ok=True)
        inp, m = manifest(a.cal, dem, disks, seed, os.path.join(w, "regenerate"))
        json.dump(m, open(f"{inp}/manifest_case.json", "w"), indent=1)
        t0 = time.time()
        r = subprocess.run([a.cal, "run", "--manifest", f"{inp}/manifest_case.json", "--out", f"{w}/out"],
                           capture_output=True, text=True)
        wall = time.time() - t0
        open(f"{w}/calibrate.log", "w").write(r.stdout + r.stderr)
        status = "ok" if r.returncode == 0 else "refused: " + " ".join(
            (l.strip() for l in (r.stdout + r.stderr).splitlines() if "rror" in l or "outside" in l)).replace(",", ";")[:200]
        cal = f"{w}/out/calibration.json"
        f = json.load(open(cal))["fits"] if r.returncode == 0 and os.path.exists(cal) else {}
        e7, e8, k = f.get("eq7", {}), f.get("eq8", {}), f.get("kappa", {})
        if not f and os.path.exists(f"{w}/out/fits/fig12_eq7_curve.csv"):
            # refused by validation (e.g. h_N <= 0): the fits were made and their curves written;
            # a, n from two points of the adopted eq. (7) curve, b from the eq. (8) line (no intervals)
            c7 = [l.split(",") for l in open(f"{w}/out/fits/fig12_eq7_curve.csv").read().split()[1:]]
            (x1, y1), (x2, y2) = [(float(r[0]), float(r[1])) for r in (c7[0], c7[-1])]
            n7 = __import__("math").log(y2 / y1) / __import__("math").log(x2 / x1)
            c8 = [l.split(",") for l in open(f"{w}/out/fits/fig13_eq8_curve.csv").read().split()[1:]]
            b8 = float(c8[-1][2]) / float(c8[-1][0])
            e7 = {"a": {"value": y1 / x1 ** n7}, "n": {"value": n7}}
            e8 = {"b_total": {"value": b8}}
            k = {"total": {"value": y1 / x1 ** n7 / b8}}
            status += " [a n b kappa from fits/fig12_eq7_curve.csv and fig13_eq8_curve.csv; no intervals]"
        row = [label, disks, seed,
               val(e7, "a", "value"), *(val(e7, "a", "ci95") or [None, None]),
               val(e7, "n", "value"), *(val(e7, "n", "ci95") or [None, None]), val(e7, "r2"), val(e7, "n_points"),
               val(e8, "b_total", "value"), *(val(e8, "b_total", "ci95") or [None, None]), val(e8, "r2"),
               val(e8, "n_points"),
               val(k, "total", "value"), *(val(k, "total", "ci95") or [None, None]), val(k, "dem_peak_q_over_p"),
               status, round(wall, 1), dem_cpu(dem, disks), note]
        rows.append(row)
        print(label, status, f"a={row[3]} n={row[6]} b={row[11]} kappa={row[16]} ({wall:.1f} s)", flush=True)
    fmt = lambda v: "" if v is None else (f"{v:.6g}" if isinstance(v, float) else str(v))
    with open(a.out + ".tmp", "w") as o:
        o.write("# kappa and n per DEM case: docs/dem_studies/fits/fit_cases.py (command in docs/dem.md); "
                "eq7 starts 50/100/200 kPa, x <= 4; eq8 total normalisation, contact stress, p = 50 kPa snapshots; "
                "hardening_source isotropic\n")
        o.write(",".join(cols) + "\n")
        for r in rows:
            o.write(",".join(fmt(v) for v in r) + "\n")
    os.replace(a.out + ".tmp", a.out)
    plot(a.out, cols, rows)


def plot(out, cols, rows):
    """fits.png: eq. (7) n and kappa = a/b against the specimen size (working-friction
    preparation f16, filled; other preparations at their size, open), with 95 % intervals."""
    base = os.path.splitext(out)[0]
    dat = base + "_plot.dat"
    ix = {c: i for i, c in enumerate(cols)}
    with open(dat, "w") as f:
        for r in rows:
            g = lambda c: r[ix[c]] if r[ix[c]] is not None else float("nan")
            prep = r[0].split("_")[1]  # case labels <disks>_<preparation>_<seed or source>
            f.write("%d %g %g %g %g %g %g %d %s\n" % (r[ix["disks"]], g("eq7_n"), g("eq7_n_lo"), g("eq7_n_hi"), g("kappa"),
                                                    g("kappa_lo"), g("kappa_hi"), 1 if prep == "f16" else 0, prep))
    gp = base + ".gp"
    with open(gp, "w") as f:
        f.write(f"""set terminal pngcairo size 1400,600 font ',11'
set output '{base}.png'
set termoption noenhanced
set multiplot layout 1,2 title 'eq. (7) n and kappa = a/b per DEM case (microplast-calibrate; starts 50/100/200 kPa, x <= 4; 95 % intervals)'
set logscale x
set xrange [350:8000]
set grid
set xlabel 'disks'
set key top right
set ylabel 'n of eqs. (7), (10)'
plot '{dat}' u ($8==1?$1:1/0):2:3:4 w yerrorbars pt 7 ps 1.3 t 'preparation at 16 deg (presets)', \
     '' u ($8==0?$1*1.04:1/0):2:9 w labels point pt 6 ps 1.3 offset 2,0 t 'other preparations (label)', \
     1 dt 3 lc rgb 'black' t 'validation limit n <= 1', 0.6 dt 2 lc rgb 'red' t 'paper 0.6'
set ylabel 'kappa = a/b (total normalisation)'
plot '{dat}' u ($8==1?$1:1/0):5:6:7 w yerrorbars pt 7 ps 1.3 t 'preparation at 16 deg (presets)', \
     '' u ($8==0?$1*1.04:1/0):5:9 w labels point pt 6 ps 1.3 offset 2,0 t 'other preparations (label)', \
     0.813 dt 2 lc rgb 'red' t 'paper 0.813'
unset multiplot
""")
    subprocess.run(["gnuplot", gp], check=False)


if __name__ == "__main__":
    main()
