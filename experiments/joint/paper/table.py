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

# where each interval's width comes from: the lab pile's one realisation (each seed fitted alone,
# their spread) and the simulations' noise
print("\n| objective | seeds' own answers (sd) | lab realisation's half-width | misfit floor | misfit noise |")
print("|---|---|---|---|---|")
fits = {}
for label, name in rows:
    f = res / name / "result.toml"
    if not f.exists():
        continue
    t = tomllib.loads(f.read_text())
    fits[name] = t
    answers = ", ".join(f"{a:.3f}" for a in t.get("seed_answers", []))
    print(f"| {label} | {answers} ({t.get('seed_answer_sd', float('nan')):.3f}) | +-{t.get('lab_half_width', float('nan')):.3f} "
          f"| {t['misfit_floor']:.4g} | {t['misfit_noise']:.3g} |")


def width(t):
    lo, hi = t["rolling_friction_ci95"]
    return hi - lo


if all(k in fits for k in ("joint", "aor_only", "piv_only")):
    j, a, p = (width(fits[k]) for k in ("joint", "aor_only", "piv_only"))
    print("\nReading (from the numbers above):\n")
    print(f"- Widths of the 95 % intervals: joint {j:.3f}, angle alone {a:.3f}, fields alone {p:.3f}.")
    inside = [lab for lab, name in rows if fits[name]["rolling_friction_ci95"][0] <= 0.31 <= fits[name]["rolling_friction_ci95"][1]]
    print(f"- The truth 0.31 lies inside {len(inside)} of the 3 intervals.")
    if j < a:
        print(f"- The fields narrow the angle's interval by {100 * (1 - j / a):.0f} %.")
    else:
        sj, sa = fits["joint"]["seed_answer_sd"], fits["aor_only"]["seed_answer_sd"]
        print(f"- The fields do not narrow the angle's interval: the joint one is {100 * (j / a - 1):.0f} % wider, most of it")
        print(f"  the lab realisation's part, from the seeds' own answers (sd {sj:.3f} against {sa:.3f}; with 6 seeds a")
        print("  side a ratio of sd below about 2.7 is not told from chance at 95 %, two-sided: F(0.975; 5, 5) = 7.15).")
        print("  At this box and weight the angle carries the information; the fields add none that shows.")
    if not fits["piv_only"]["identified"]:
        print(f"- The fields alone do not identify mu_r: the interval reaches a bound of the search range"
              f" ([{fits['piv_only']['rolling_friction_ci95'][0]:.3f}, {fits['piv_only']['rolling_friction_ci95'][1]:.3f}]; the"
              " coverage study's twin 4, the same lab, gave the same, results/coverage/paper_twin.md).")
