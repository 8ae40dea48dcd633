#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""results/joint/paper/README.md from the three fits run.sh copies there (joint, angle only, fields only)."""
import sys
import tomllib
from pathlib import Path

res = Path(sys.argv[1])
rows = [("angle of repose + PIV fields (joint.toml)", "joint"), ("angle of repose only (aor_only.toml)", "aor_only"),
        ("PIV fields only (piv_only.toml)", "piv_only")]
print("# The joint fit at the default size: the 30 mm angle of repose and the paper box's PIV fields\n")
print("Made by `bash experiments/joint/paper/run.sh` (see COMMAND). The lab is a twin: demcal at mu_r = 0.31 on")
print("lab seed 2004, one 30 mm pile (its angle is the target) and the loose D_t/B = 1 box of the paper, drained,")
print("rendered and measured by demcal's PIV; the candidates run seeds 1-6 of both tests on a grid of mu_r")
print("0.1-0.8 and a parabola minimiser, the interval counting the lab's one realisation (`calib/minimum_fit.hpp`).\n")
print("| objective | fitted mu_r | 95 % interval | simulations' part | truth 0.31 inside | identified | evaluations |")
print("|---|---|---|---|---|---|---|")
for label, name in rows:
    f = res / name / "result.toml"
    if not f.exists():
        print(f"| {label} | not run | | | | | |")
        continue
    t = tomllib.loads(f.read_text())
    lo, hi = t["rolling_friction_ci95"]
    slo, shi = t.get("rolling_friction_simulation_ci95", [float("nan")] * 2)
    print(f"| {label} | {t['rolling_friction']:.3f} | [{lo:.3f}, {hi:.3f}] | [{slo:.3f}, {shi:.3f}] | "
          f"{'yes' if lo <= 0.31 <= hi else 'no'} | {'yes' if t['identified'] else 'no'} | {t['evaluations']} |")
