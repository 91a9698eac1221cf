#!/usr/bin/env python3
"""Summary of material/bench/bench_against_commit.sh output: per benchmark the
median over rounds of the per-round median CPU time (µs) for the old and the
new library, the new/old ratio, and each time divided by the same round's
peer loop (reference/dependent_multiply_add_x1000). Prints a Markdown table
and writes <out_dir>/summary.csv.

    material/bench/summarise_bench.py <out_dir>
"""
import csv
import glob
import json
import os
import statistics
import sys

out = sys.argv[1]
PEER = "reference/dependent_multiply_add_x1000"


def load(version):
    rounds = []
    for path in sorted(glob.glob(os.path.join(out, f"{version}_*.json"))):
        with open(path) as f:
            data = json.load(f)
        med = {}
        its = {}
        for b in data["benchmarks"]:
            if b.get("aggregate_name") == "median":
                name = b["run_name"]
                scale = {"us": 1.0, "ns": 1e-3, "ms": 1e3}[b["time_unit"]]
                med[name] = b["cpu_time"] * scale
                if "iterations" in b and name != PEER:
                    its[name] = b.get("iterations")
        rounds.append(med)
    return rounds


old, new = load("old"), load("new")
names = [n for n in old[0] if n != PEER]
rows = []
for n in names + [PEER]:
    o = statistics.median(r[n] for r in old)
    w = statistics.median(r[n] for r in new)
    o_peer = statistics.median(r[n] / r[PEER] for r in old)
    w_peer = statistics.median(r[n] / r[PEER] for r in new)
    rows.append((n, o, w, w / o, o_peer, w_peer))
print("| benchmark | old µs | new µs | new/old | old / peer | new / peer |")
print("|---|---|---|---|---|---|")
for n, o, w, ratio, op, wp in rows:
    print(f"| {n} | {o:.3f} | {w:.3f} | {ratio:.3f} | {op:.4f} | {wp:.4f} |")
with open(os.path.join(out, "summary.csv"), "w", newline="") as f:
    wr = csv.writer(f)
    wr.writerow(["benchmark", "old_us", "new_us", "new_over_old", "old_over_peer", "new_over_peer"])
    for r in rows:
        wr.writerow([r[0]] + [f"{x:.6g}" for x in r[1:]])
