#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""results/lifting_cylinder/time_step.md from the sweep.csv of time_step/sweep.toml (argv[1]), the
command line that made it (argv[2]) and, optionally, the sweep's terminal output (argv[3]: each
point's particle-steps, a count that does not depend on what else ran on the machine)."""
import csv
import math
import re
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
steps = {}  # rayleigh_fraction -> the point's particle-steps (lift and rest, every seed)
if len(sys.argv) > 3:
    for line in open(sys.argv[3]):
        hit = re.search(r"rayleigh_fraction=([0-9.]+) .* ([0-9.e+]+) M particle-steps", line)
        if hit:
            steps[float(hit.group(1))] = float(hit.group(2)) * 1e6
ref = 0.3  # the main job's
print("| Rayleigh fraction | AoR mean (deg) | s.e. (deg) | sd (deg) | seeds | difference from 0.2 (deg) "
      "| difference from 0.3 (deg) | wall (s) | per seed on one core (s) | particle-steps / those at 0.3 |")
print("|---|---|---|---|---|---|---|---|---|---|")
by = {float(r["rayleigh_fraction"]): r for r in rows}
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
    r3 = by.get(ref)
    diff3 = "-"
    if r3 is not None and f != ref:
        m3, se3 = float(r3["aor_mean_deg"]), float(r3["aor_standard_error_deg"])
        diff3 = f"{m - m3:+.2f} +- {math.hypot(se, se3):.2f}"
    work = f"{steps[f] / steps[ref]:.2f}" if f in steps and ref in steps else "-"
    print(f"| {f:g} | {m:.2f} | {se:.2f} | {sd:.2f} | {n} | {diff} | {diff3} | {wall:.0f} | {wall * 2 / n:.0f} | {work} |")

# what the check can tell: each difference from the main job's 0.3 against its own 95 % band
if ref in by:
    print("\nAgainst the main job's 0.3, each fraction's difference and its 95 % band (1.96 s.e.; 4 seeds a side,")
    print("so a shift smaller than the band cannot be seen by this check):\n")
    m3, se3 = float(by[ref]["aor_mean_deg"]), float(by[ref]["aor_standard_error_deg"])
    for f, r in sorted(by.items()):
        if f == ref:
            continue
        m, se = float(r["aor_mean_deg"]), float(r["aor_standard_error_deg"])
        d, band = m - m3, 1.96 * math.hypot(se, se3)
        verdict = "within" if abs(d) <= band else "outside"
        print(f"- {f:g}: {d:+.2f} deg, band +-{band:.2f} deg: {verdict} the seed noise")
