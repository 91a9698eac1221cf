#!/usr/bin/env python3
"""The decision table of the eq. (7) seeds study (session 8): one column per calibration.json.
   python3 docs/dem_studies/eq7_s8/table.py OUT.csv LABEL=DIR/calibration.json ...
Prints a markdown table (kappa, n with 95 % intervals and half-widths, a, b_total, h_N, MCC lambda/kappa/M/e_N)
and writes the same numbers to OUT.csv (one row per calibration)."""
import csv, json, sys

out, cols = sys.argv[1], [a.split("=", 1) for a in sys.argv[2:]]
rows = []
for label, path in cols:
    c = json.load(open(path))
    ms, mcc, f = c["microstructural"], c["modified_cam_clay"], c["fits"]
    k, n, a, b = ms["kappa"], f["eq7"]["n"], f["eq7"]["a"], f["eq8"]["b_total"]
    rows.append({"label": label, "isotropic_seeds": " ".join(map(str, f["eq7"].get("isotropic_seeds", []))),
                 "kappa": k["value"], "kappa_lo": k["ci95"][0], "kappa_hi": k["ci95"][1],
                 "n": n["value"], "n_lo": n["ci95"][0], "n_hi": n["ci95"][1],
                 "a": a["value"], "a_lo": a["ci95"][0], "a_hi": a["ci95"][1], "b_total": b["value"],
                 "h_N": ms["h_N"]["value"], "h_N_lo": ms["h_N"]["ci95"][0], "h_N_hi": ms["h_N"]["ci95"][1],
                 "mcc_lambda": mcc["lambda"]["value"], "mcc_kappa": mcc["kappa"]["value"], "mcc_M": mcc["M"]["value"],
                 "mcc_e_N": mcc["e_N"]["value"], "eq7_points": f["eq7"]["n_points"], "eq7_r2": f["eq7"]["r2"]})
with open(out, "w", newline="") as fh:
    w = csv.DictWriter(fh, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
iv = lambda r, k, d=3: f"{r[k]:.{d}f} [{r[k + '_lo']:.{d}f}, {r[k + '_hi']:.{d}f}] (±{(r[k + '_hi'] - r[k + '_lo']) / 2:.{d}f})"
print("| parameter | " + " | ".join(r["label"] for r in rows) + " |")
print("|---" * (len(rows) + 1) + "|")
for name, fmt in [("isotropic seeds", lambda r: r["isotropic_seeds"]), ("κ", lambda r: iv(r, "kappa")), ("n", lambda r: iv(r, "n")),
                  ("a", lambda r: iv(r, "a", 4)), ("b_total", lambda r: f"{r['b_total']:.4f}"),
                  ("h_N", lambda r: f"{r['h_N']:.2f} [{r['h_N_lo']:.2f}, {r['h_N_hi']:.2f}]"),
                  ("MCC λ / κ / M / e_N", lambda r: f"{r['mcc_lambda']:.5f} / {r['mcc_kappa']:.3g} / {r['mcc_M']:.3f} / {r['mcc_e_N']:.3f}"),
                  ("eq. (7) points / R²", lambda r: f"{r['eq7_points']} / {r['eq7_r2']:.3f}")]:
    print(f"| {name} | " + " | ".join(fmt(r) for r in rows) + " |")
