#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""results/lifting_cylinder/time_step.md from the sweep.csv of time_step/sweep.toml (argv[1]) and the
command line that made it (argv[2])."""
import csv
import math
import sys

rows = list(csv.DictReader(open(sys.argv[1])))
print("# Time step of the lifting-cylinder test\n")
print(f"Made by `{sys.argv[2]}`.\n")
print("The default calibration's protocol (D = H = 30 mm, S = 3, walls of the grains' own material, fill")
print("settled at mu_s = 0.4, mu_r = 0.3) at mu_s = 0.4, mu_r = 0.2, with the time step a fraction of the")
print("smallest grain's Rayleigh time (every stage; each fraction makes its own packings, so the columns")
print("differ by a realisation as well as by the step). Silhouette estimator; the wall time is the sweep")
print("point's (its seeds side by side, one core each), so one seed's fill + lift + rest on one core is")
print("about wall x 2 / seeds (2 cores).\n")
print("| Rayleigh fraction | AoR mean (deg) | s.e. (deg) | sd (deg) | seeds | difference from 0.2 (deg) | wall (s) | per seed on one core (s) |")
print("|---|---|---|---|---|---|---|---|")
base = None
for r in rows:
    f = float(r["rayleigh_fraction"])
    m, se, sd, n = float(r["aor_mean_deg"]), float(r["aor_standard_error_deg"]), float(r["aor_sd_deg"]), int(r["seeds"])
    wall = float(r["wall_seconds"])
    if base is None:
        base = (m, se)
    d = m - base[0]
    dse = math.hypot(se, base[1])
    diff = "-" if f == float(rows[0]["rayleigh_fraction"]) else f"{d:+.2f} +- {dse:.2f}"
    print(f"| {f:g} | {m:.2f} | {se:.2f} | {sd:.2f} | {n} | {diff} | {wall:.0f} | {wall * 2 / n:.0f} |")
