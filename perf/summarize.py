#!/usr/bin/env python3
"""Summarise a recorded run: per instance and budget, every solver's mean and best cost over
seeds, the gap of the mean to the best lower bound, and the ratio of phasetsp's mean cost to
each peer's (below 1: phasetsp is cheaper). usage: summarize.py RUN_DIR"""
import csv
import math
import sys
from collections import defaultdict

run = sys.argv[1]
bounds = {}
with open(f"{run}/bounds.csv") as f:
    for r in csv.DictReader(f):
        # A bound the command could not compute is recorded as None (or null): skip it.
        vals = [float(r[k]) for k in ("assignment", "lagrangian") if r[k] not in ("None", "null", "")]
        if vals:
            bounds[r["instance"]] = max(vals)
rows = defaultdict(list)
order = []
with open(f"{run}/raw.csv") as f:
    for r in csv.DictReader(f):
        key = (r["instance"], float(r["budget"]))
        if key not in order:
            order.append(key)
        rows[key].append(r)

print("| instance | budget s | solver | runs | mean cost | best cost | gap of mean to bound | phasetsp-2t / solver |")
print("|---|---:|---|---:|---:|---:|---:|---:|")
for key in order:
    inst, budget = key
    by = defaultdict(list)
    fails = defaultdict(int)
    for r in rows[key]:
        c = float(r["cost"])
        if r["status"] == "ok" and not math.isnan(c):
            by[r["solver"]].append(c)
        else:
            fails[r["solver"]] += 1
    lb = bounds.get(inst)
    ours = by.get("phasetsp-2t")
    ours_mean = sum(ours) / len(ours) if ours else None
    for solver in sorted(set(list(by) + list(fails)), key=lambda s: (not s.startswith("phasetsp"), s)):
        cs = by.get(solver, [])
        if not cs:
            print(f"| {inst} | {budget:g} | {solver} | 0 | no tour ({fails[solver]} failed) | | | |")
            continue
        mean = sum(cs) / len(cs)
        gap = f"{100 * (mean - lb) / lb:.3f}%" if lb else ""
        ratio = f"{ours_mean / mean:.5f}" if ours_mean and solver != "phasetsp-2t" else ""
        print(f"| {inst} | {budget:g} | {solver} | {len(cs)} | {mean:.4f} | {min(cs):.4f} | {gap} | {ratio} |")
