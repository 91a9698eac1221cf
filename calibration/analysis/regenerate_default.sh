#!/usr/bin/env bash
# Regenerates the embedded default calibration from the DEM data committed in
# calibration/data/dem/:
#   manifest (calibration/data/fits/inputs/manifest.json, paths into
#   calibration/data/dem/) -> microplast-calibrate run ->
#   calibration/data/default_calibration.json + calibration/data/fits/
#
#   calibration/analysis/regenerate_default.sh [--build DIR] [--disks N] [--set TAG] [--shear-set TAG] [--work DIR] [--dry-run] [--manifest-only] [--dem-dir DIR]
#                                              [--extra-isotropic DIR]... [--extra-shear DIR]...
#
# --disks selects the committed data set: calibration/data/dem/isotropic_<N>/
# (isotropic 5 kPa -> 1 MPa with holds and unload-reload cycles) and
# calibration/data/dem/shear_p<kPa>_<N>/ (constant-p shearing, every p found).
# The default is the largest N for which both exist. --set TAG takes the
# folders isotropic_<N>_<TAG>/ and shear_p<kPa>_<N>_<TAG>/ instead (e.g. --set s6: the
# session-6 set of calibration/data/dem/*_5651_s6; the manifest then points into them). --shear-set TAG takes the
# shear folders shear_p<kPa>_<N>_<TAG>/ from another set than the isotropic run (e.g. --set s6 --shear-set s9:
# the session-6 isotropic run with the session-9 shear runs, restarted from the s6 packings with the ramped
# shear start, docs/dem.md); the default is --set's TAG. No DEM run is made: the
# DEM runs themselves are documented in docs/dem.md (microplast-dem presets
# 'isotropic' and 'shear_p<kPa>'), and take hours at 5651 disks on 2 cores.
# --dry-run writes the manifest and the fit into --work without installing.
# --extra-isotropic DIR (repeatable) adds DIR/isotropic.timeseries.csv (another seed of the isotropic preset
# at the same disk count, e.g. calibration/data/dem/isotropic_5651_s7_seed2) to the manifest's isotropic list:
# eq. (7) pools its hold ends with those of the set's own run (one N_start per run and start); elasticity,
# hardening and the NCL stay from the set's run ('cycles').
# --extra-shear DIR (repeatable) adds the constant-p run of DIR (DIR/shear_p<kPa>.timeseries.csv and its
# shear_p<kPa>_shear_*.contacts.csv snapshots, e.g. calibration/data/dem/shear_p50_5651_s15_seed2, another seed
# of the same preset at the same disk count) to the manifest's shear list, after the set's own runs and marked
# "pooled": true: eq. (8), M, h_N, lambda, phi_cs and R_peak pool it with them (every run one weight);
# Figs. 6-9 stay on the set's own run at p_ref (the first listed); the network moduli stay the set's.
# Every isotropic and shear entry of the manifest carries "seed", read from its series' '# seed:'
# comment; the top-level "seed" (provenance.seed) is that of the set's own runs (shear + its isotropic
# run, which must agree); the scenario string names each extra run's seed.
# --manifest-only writes only the manifest it would fit (--work/inputs/manifest.json): no fit, no
# install, no microplast-calibrate needed.
# A warning goes to stderr when the adopted eq. (7) fit has a single start pressure (a set with
# one shear pressure, e.g. only shear_p50): its n and kappa rest on one start and move far
# (docs/dem.md, "kappa and n of the session-4 set").
# Takes seconds (docs/calibration.md gives the measured time).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build="$root/build/release"
work="${TMPDIR:-/tmp}/microplast_default_$$"
disks=""
set_suffix=""
shear_suffix=""
shear_set=0
install=1
manifest_only=0
dem_dir=""
extra_iso=()
extra_shear=()
fit_args=()  # the options that choose the data, recorded in the manifest ("regenerate_args")
rel_root() { case "$1" in "$root"/*) echo "${1#"$root"/}" ;; *) echo "$1" ;; esac; }
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --disks) disks="$2"; fit_args+=(--disks "$2"); shift 2 ;;
    --set) set_suffix="_$2"; fit_args+=(--set "$2"); shift 2 ;;
    --shear-set) shear_suffix="_$2"; shear_set=1; fit_args+=(--shear-set "$2"); shift 2 ;;
    --dry-run) install=0; shift ;;
    --manifest-only) install=0; manifest_only=1; shift ;;
    --dem-dir) dem_dir=$(cd "$2" && pwd); fit_args+=(--dem-dir "$(rel_root "$dem_dir")"); shift 2 ;;  # DEM data sets elsewhere (regenerate_from_scratch.sh)
    --extra-isotropic) [ -f "$2/isotropic.timeseries.csv" ] || { echo "--extra-isotropic $2: no isotropic.timeseries.csv there" >&2; exit 2; }
                       extra_iso+=("$(cd "$2" && pwd)"); fit_args+=(--extra-isotropic "$(rel_root "${extra_iso[-1]}")"); shift 2 ;;
    --extra-shear) ls "$2"/shear_p*.timeseries.csv > /dev/null 2>&1 || { echo "--extra-shear $2: no shear_p<kPa>.timeseries.csv there" >&2; exit 2; }
                   extra_shear+=("$(cd "$2" && pwd)"); fit_args+=(--extra-shear "$(rel_root "${extra_shear[-1]}")"); shift 2 ;;
    --skip-dem) shift ;;  # accepted for compatibility: no DEM is ever run here
    *) echo "unknown option $1 (options: --build DIR --disks N --set TAG --shear-set TAG --work DIR --dry-run --manifest-only --dem-dir DIR --extra-isotropic DIR --extra-shear DIR)" >&2; exit 2 ;;
  esac
done
cal="$build/calibration/analysis/microplast-calibrate"
[ "$manifest_only" = 1 ] || [ -x "$cal" ] || { echo "missing $cal (build the target microplast-calibrate first, or pass --build)" >&2; exit 1; }
dem="${dem_dir:-$root/calibration/data/dem}"
[ "$shear_set" = 1 ] || shear_suffix="$set_suffix"
if [ -z "$disks" ]; then
  for d in $(ls -d "$dem"/isotropic_*"$set_suffix" 2>/dev/null | sed "s/$set_suffix\$//; s/.*_//" | grep -E '^[0-9]+$' | sort -n); do
    ls -d "$dem"/shear_p*_"$d$shear_suffix" > /dev/null 2>&1 && disks="$d"
  done
fi
[ -n "$disks" ] || { echo "no committed DEM data set (calibration/data/dem/isotropic_<N>$set_suffix and shear_p<kPa>_<N>$shear_suffix)" >&2; exit 2; }
[ -d "$dem/isotropic_$disks$set_suffix" ] || { echo "missing $dem/isotropic_$disks$set_suffix" >&2; exit 2; }
t0=$(date +%s.%N)
data="$root/calibration/data"
in="$work/inputs"
[ "$install" = 1 ] && in="$data/fits/inputs"
mkdir -p "$work" "$in"
rm -f "$in"/*
REGEN_ARGS=$(printf '%s\n' "${fit_args[@]}") \
python3 - "$dem" "$in" "$disks" "$set_suffix" "$shear_suffix" "${extra_iso[@]}" -- "${extra_shear[@]}" <<'PY'
import glob, json, os, re, sys
dem, inp, disks, sfx, shear_sfx = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]
cut = sys.argv.index("--", 6)
extra, extra_shear = sys.argv[6:cut], sys.argv[cut + 1:]
rel = lambda p: os.path.relpath(p, inp)

def stages(series):
    for l in open(series):
        if l.startswith("# stages:"):
            return [s.split("=", 1)[1] for s in l.split(":", 1)[1].split()]
    raise SystemExit(f"{series}: no '# stages:' comment")

def header(f, key):
    """the value of the '# key:' comment at the top of a CSV file (None if absent)"""
    for l in open(f):
        if not l.startswith("#"):
            break
        if l.startswith(f"# {key}:"):
            return l.split(":", 1)[1].strip()
    return None

def warn_without_provenance(d, series):
    """a warning for a run folder that says nothing of the code that made it: neither a commit.txt (the
    archived sets' record) nor a '# program:' comment in its series (microplast-dem writes its version,
    commit included, there; until session 35 every fresh run was warned about)"""
    if not os.path.exists(f"{d}/commit.txt") and header(series, "program") is None:
        print(f"warning: {d} has no commit.txt and its {os.path.basename(series)} no '# program:' comment (provenance)",
              file=sys.stderr)

def seed(series):
    """the specimen seed of a DEM run: its time series' '# seed:' comment (microplast-dem writes it)"""
    s = header(series, "seed")
    if s is None:
        raise SystemExit(f"{series}: no '# seed:' comment (the run's seed cannot be recorded)")
    if s.startswith("packing:"):
        raise SystemExit(f"{series}: '# seed: {s}': the specimen was read from a packing file; the default "
                         "calibration is made from preset runs generated from a seed (write the manifest by hand "
                         "for runs from a packing, docs/calibration.md)")
    return int(s)

iso = f"{dem}/isotropic_{disks}{sfx}/isotropic.timeseries.csv"
names = [s for s in stages(iso) if s != "prep"]
m = {"source": "dem", "disks": disks, "p_ref": 50e3, "iso_p_min": 5e3, "ncl_p_min": 100e3,
     "isotropic": [{"series": rel(iso), "seed": seed(iso), "stages": names, "reduce": "stage_end",
                    "p_starts": [5e3, 20e3, 50e3, 100e3, 200e3]}],
     "cycles": {"series": rel(iso), "stages": names, "reduce": "stage_end"},
     "shear": []}
# further isotropic runs (other seeds): eq. (7) only
for d in extra:
    ts = f"{d}/isotropic.timeseries.csv"
    warn_without_provenance(d, ts)
    m["isotropic"].append({"series": rel(ts), "seed": seed(ts), "stages": [s for s in stages(ts) if s != "prep"],
                           "reduce": "stage_end", "p_starts": m["isotropic"][0]["p_starts"]})
ps = []
def shear_entry(d, kp):
    """the manifest entry of the constant-p run in folder d at kp kPa (None without the snapshots)"""
    ts = f"{d}/shear_p{kp}.timeseries.csv"
    if not os.path.exists(ts):
        return None
    # the hydrostatic state first, then every sheared snapshot in the order of eps_1, then the peak
    # every sheared snapshot (eps1_*, early ones at small q/p, ...) in the order of its eps_1
    def eps1(f):
        v = header(f, "eps_1")
        return 1e9 if v is None else float(v)
    labels_out = ("start", "peak", "end")
    snaps = [f for f in glob.glob(f"{d}/shear_p{kp}_shear_*.contacts.csv")
             if not any(f.endswith(f"_shear_{x}.contacts.csv") for x in labels_out)]
    snaps.sort(key=eps1)
    start = f"{d}/shear_p{kp}_shear_start.contacts.csv"
    peak = f"{d}/shear_p{kp}_shear_peak.contacts.csv"
    if not os.path.exists(start) or not snaps:
        return None
    lst = [start] + snaps + ([peak] if os.path.exists(peak) else [])
    return {"series": rel(ts), "seed": seed(ts), "stages": ["shear"], "snapshots": [rel(s) for s in lst]}
for d in sorted(glob.glob(f"{dem}/shear_p*_{disks}{shear_sfx}"), key=lambda d: int(re.search(r"shear_p(\d+)_", d).group(1))):
    kp = int(re.search(r"shear_p(\d+)_", d).group(1))
    e = shear_entry(d, kp)
    if e is None:
        continue
    m["shear"].append(e)
    ps.append(kp)
# further constant-p runs (other seeds), after the set's own: pooled into the fits
pooled = []
for d in extra_shear:
    tss = glob.glob(f"{d}/shear_p*.timeseries.csv")
    if len(tss) != 1:
        raise SystemExit(f"--extra-shear {d}: {len(tss)} shear_p<kPa>.timeseries.csv files there (one run per folder)")
    kp = int(re.search(r"shear_p(\d+)\.timeseries", tss[0]).group(1))
    if kp not in ps:
        raise SystemExit(f"--extra-shear {d}: a run at {kp} kPa, but the set's own runs are at {ps} kPa (pool seeds at the set's pressures)")
    if header(tss[0], "n_particles") not in (None, str(disks)):
        raise SystemExit(f"--extra-shear {d}: {header(tss[0], 'n_particles')} disks, the set has {disks}")
    e = shear_entry(d, kp)
    if e is None:
        raise SystemExit(f"--extra-shear {d}: no shear_p{kp}_shear_start.contacts.csv or no sheared snapshots there")
    warn_without_provenance(d, tss[0])
    e["pooled"] = True
    m["shear"].append(e)
    pooled.append((d, kp, e["seed"]))
# eq. (7): kappa = a/b pairs a with the b measured in shear, so the adopted
# eq. (7) fit uses the starts at the shear pressures (docs/calibration.md)
m["eq7_adopted_starts"] = [kp * 1e3 for kp in ps if kp * 1e3 in m["isotropic"][0]["p_starts"]] or m["isotropic"][0]["p_starts"]
# small-strain moduli of the contact network at the isotropic holds at the shear pressures (and the start
# of every shear run): the hold snapshots with their particle files (a fresh run of the isotropic preset
# writes them at every hold), else, below, the packing of that hold beside the shear run. The committed
# set s6 keeps no particle files, so until session 16 this was the same three holds by the second route;
# restricting the first route to the shear pressures makes a fresh run (regenerate_from_scratch.sh) fit
# the same network as the committed data.
def hold_kpa(f):
    g = re.search(r"_iso_(\d+)kPa_end\.contacts\.csv$", f)
    return int(g.group(1)) if g else None
m["network"] = [rel(f) for f in sorted(glob.glob(f"{dem}/isotropic_{disks}{sfx}/isotropic_iso_*_end.contacts.csv"))
                if hold_kpa(f) in ps and os.path.exists(f.replace(".contacts.csv", ".particles.csv"))]
# runs without particle files: the packing a shear run started from is the state of the
# isotropic hold at its pressure (positions x y r, id = line)
for pk in sorted(glob.glob(f"{dem}/shear_p*_{disks}{shear_sfx}/packing_iso_*kPa_{disks}.txt")):
    kpa = re.search(r"packing_iso_(\d+)kPa_", pk).group(1)
    cf = f"{dem}/isotropic_{disks}{sfx}/isotropic_iso_{kpa}kPa_end.contacts.csv"
    if os.path.exists(cf) and not os.path.exists(cf.replace(".contacts.csv", ".particles.csv")):
        m["network"].append({"contacts": rel(cf), "packing": rel(pk)})
if not m["shear"]:
    raise SystemExit(f"no shear runs with snapshots for {disks} disks")
# top-level seed (provenance.seed): the seed of the set's own runs, i.e. the shear runs and the
# set's isotropic run (every entry also carries its own seed, read from its series)
own = sorted({e["seed"] for e in m["shear"] if not e.get("pooled")} | {m["isotropic"][0]["seed"]})
if len(own) != 1:
    raise SystemExit(f"the set's own runs (isotropic_{disks}{sfx}, shear_p*_{disks}{shear_sfx}) have seeds {own}: one set, one seed")
m = {"source": m.pop("source"), "seed": own[0], **m}
m["scenario"] = (f"microplast-dem presets 'isotropic' and 'shear_p<kPa>', {disks} disks between walls, seed {own[0]} "
                 f"(calibration/data/dem/*_{disks}{sfx}); constant-p shearing at " + ", ".join(map(str, ps)) + " kPa"
                 + (f" (calibration/data/dem/shear_p*_{disks}{shear_sfx})" if shear_sfx != sfx else ""))
if pooled:
    m["scenario"] += "; pooled with the constant-p runs " + ", ".join(
        f"{os.path.relpath(d, dem)} (seed {sd})" for d, kp, sd in pooled)
if extra:
    m["scenario"] += "; eq. (7) also from the isotropic runs " + ", ".join(
        f"{os.path.relpath(d, dem)} (seed {e['seed']})" for d, e in zip(extra, m["isotropic"][1:]))
if disks != 5651:
    m["notes"] = f"DEM specimens of {disks} disks, not the paper's 5651 (calibration/data/fits/README.md)."
# the options of this script that chose the data (paths relative to the repository root): the manifest can be
# rewritten from the committed data with them (test EmbeddedDefault.ManifestIsWhatRegenerateDefaultWrites)
m["regenerate_args"] = [a for a in os.environ.get("REGEN_ARGS", "").split("\n") if a]
json.dump(m, open(f"{inp}/manifest.json", "w"), indent=1)
print(f"manifest: {disks} disks, isotropic run + shear at {ps} kPa" + (f" + {len(pooled)} pooled shear runs" if pooled else ""))
if len(m["eq7_adopted_starts"]) == 1:
    print(f"warning: the adopted eq. (7) fit has a single start ({m['eq7_adopted_starts'][0] / 1e3:g} kPa: shear runs only at "
          f"{ps} kPa); n and kappa from one start are not robust (docs/dem.md: a 50-kPa-only set gave n 0.41, kappa 1.43 "
          f"against 0.62, 0.94 from three starts). Add shear_p100 and shear_p200 for the three-start fit.", file=sys.stderr)
PY
if [ "$manifest_only" = 1 ]; then
  echo "manifest only (no fit, nothing installed): $in/manifest.json"
  exit 0
fi
# The constant-p 50 kPa series is also copied beside the manifest: the driver
# stage of ./run.sh compares the models with calibration/data/fits/inputs/*shear_p50*.
[ -f "$dem/shear_p50_$disks$shear_suffix/shear_p50.timeseries.csv" ] && cp "$dem/shear_p50_$disks$shear_suffix/shear_p50.timeseries.csv" "$in/shear_p50.timeseries.csv"
"$cal" run --manifest "$in/manifest.json" --out "$work/out"

if [ "$install" = 1 ]; then
  mkdir -p "$data/fits"
  rm -f "$data/fits/"*.csv  # README.md (what the default was fitted from) is kept
  cp "$work/out/fits/"*.csv "$data/fits/"
  cp "$work/out/paper_comparison.md" "$data/fits/paper_comparison.md"
  "$cal" validate "$work/out/calibration.json" --copy-to "$data/default_calibration.json" > /dev/null
  rm -rf "$data/fits/variants"
  mkdir -p "$data/fits/variants"
  for v in "$work/out/variants/"*.json; do "$cal" validate "$v" --copy-to "$data/fits/variants/$(basename "$v")" > /dev/null; done
  # the figures of docs/ that come from the calibration
  figs="$root/docs/figures"
  mkdir -p "$figs"
  for f in fig06_rose fig12_eq7 fig14_yield; do cp "$work/out/figures/$f.png" "$figs/"; done
  cp "$work/out/fits/"fig06_*.csv "$work/out/fits/"fig12_*.csv "$work/out/fits/"fig14_*.csv "$figs/"
  echo "default calibration regenerated from $disks-disk DEM data in $(echo "$(date +%s.%N) - $t0" | bc) s: $data/default_calibration.json"
  # the models against the DEM (material-point driver), if it is built
  if [ -x "$build/material/driver/microplast-point" ]; then
    t1=$(date +%s.%N)
    "$root/calibration/analysis/compare_models.sh" --build "$build" --fit "$work/out" --out "$work/compare" > /dev/null
    rm -rf "$data/fits/compare"
    mkdir -p "$data/fits/compare"
    cp "$work/compare/compare_rms_all.csv" "$data/fits/compare/"
    for d in "$work/compare"/*/run*; do
      v=$(basename "$(dirname "$d")"); r=$(basename "$d")
      cp "$d/compare_dem.png" "$data/fits/compare/${v}_${r}.png"
      cp "$d/compare_rms.csv" "$data/fits/compare/${v}_${r}_rms.csv"
    done
    # docs/figures/compare_*: the default calibration against the first shear run (50 kPa)
    d0="$work/compare/default/run0"
    cp "$d0/compare_dem.png" "$d0/compare_rms.csv" "$d0/compare_microstructural.csv" "$d0/compare_modified_cam_clay.csv" "$figs/"
    cp "$work/compare/compare_rms_all.csv" "$figs/compare_rms_all.csv"
    echo "models against the DEM in $(echo "$(date +%s.%N) - $t1" | bc) s: $data/fits/compare/compare_rms_all.csv"
  else
    echo "microplast-point not built in $build: the comparison with the DEM (compare_models.sh) was skipped"
  fi
else
  echo "fit from $disks-disk DEM data in $(echo "$(date +%s.%N) - $t0" | bc) s: $work/out (not installed)"
fi
