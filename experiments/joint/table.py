#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""results/joint/README.md from the three result files run.sh copies there (joint, PIV only, AoR only)."""
import sys
import tomllib
from pathlib import Path

res = Path(sys.argv[1])
rows = [("angle of repose + PIV fields (tiny_joint.toml)", "result.toml"),
        ("PIV fields only (tiny_piv_only.toml)", "result_piv_only.toml"),
        ("angle of repose only (tiny_aor_only.toml)", "result_aor_only.toml")]
print("# Joint calibration: angle of repose and PIV fields at once (tiny sizes)\n")
print("Made by `bash experiments/joint/run.sh` (see COMMAND). The \"lab\" is demcal itself at rolling friction")
print("mu_r = 0.3 (the angle from `truth_cylinder.toml`, the fields from demcal's PIV of the rendered truth box);")
print("each fit runs the same 7-point grid and parabola (`engine/grid_fit.hpp`) on 2 seeds, with the interval")
print("the mu_r whose fitted misfit lies within 1.96 noise of the minimum. The three rows differ only in")
print("which terms the objective sums.\n")
print("| objective | fitted mu_r | 95 % interval | width | identified | evaluations |")
print("|---|---|---|---|---|---|")
for label, name in rows:
    t = tomllib.loads((res / name).read_text())
    lo, hi = t["rolling_friction_ci95"]
    print(f"| {label} | {t['rolling_friction']:.3f} | [{lo:.3f}, {hi:.3f}] | {hi - lo:.3f} | "
          f"{'yes' if t['identified'] else 'no'} | {t['evaluations']} |")
print()
for label, name in rows:
    t = tomllib.loads((res / name).read_text())
    if "note" in t:
        print(f"- {label}: {t['note']}")
j = tomllib.loads((res / "result.toml").read_text())
v = tomllib.loads((res / "result_piv_only.toml").read_text())
a = tomllib.loads((res / "result_aor_only.toml").read_text())
wj = j["rolling_friction_ci95"][1] - j["rolling_friction_ci95"][0]
wv = v["rolling_friction_ci95"][1] - v["rolling_friction_ci95"][0]
print("\n## What the angle of repose adds\n")
if j["identified"] and (not v["identified"] or wj < wv):
    wa = a["rolling_friction_ci95"][1] - a["rolling_friction_ci95"][0]
    print(f"Here it narrows the interval: {wv:.3f} wide from the PIV fields alone"
          f"{'' if v['identified'] else ' (not identified)'}, {wa:.3f} from the angle alone"
          f"{'' if a['identified'] else ' (not identified)'}, {wj:.3f} with both. Two independent terms add")
    print("their curvatures, so the joint width should be about 1 / sqrt(1 / w_piv^2 + 1 / w_angle^2)"
          f" = {1 / (1 / wv**2 + 1 / wa**2) ** 0.5:.3f}")
    print("(the noises of the two terms differ, so this is a rough check, not a prediction). Both truths here are")
    print("demcal's own at mu_r = 0.3, a tiny cylinder and a tiny box on 2 seeds: at the 30 mm default size the angle's")
    print("slope against its seed noise is larger, and a joint fit there has not been run.")
else:
    print(f"Here it does not narrow the interval: {wv:.3f} wide from the PIV fields alone"
          f"{'' if v['identified'] else ' (not identified)'}, {wj:.3f} with the angle"
          f"{'' if j['identified'] else ' (not identified)'}. The tiny cylinder's angle alone does"
          f"{'' if a['identified'] else ' not'} identify mu_r (its misfit noise is {a['misfit_noise']:.2g} against"
          f" a floor of {a['misfit_floor']:.2g}): at these sizes the seed-to-seed scatter of the angle is as large")
    print("as its response to mu_r over the grid; summed with the PIV misfit, that noisy, nearly flat term")
    print("leaves a misfit the parabola no longer finds curved. An angle can only narrow the interval where its")
    print("noise is small against its slope (the 30 mm default calibration: 47 deg per unit mu_r against a")
    print("seed spread of about 1 deg); a joint fit at that size has not been run.")
print("\nPer-part information of the joint fit: `information.md` / `information.png`; misfit against mu_r:")
print("`objective.png`; every evaluation: `evaluations.csv`.")
