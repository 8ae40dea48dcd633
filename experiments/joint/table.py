#!/usr/bin/env python3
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
print("\nPer-part information of the joint fit: `information.md` / `information.png`; misfit against mu_r:")
print("`objective.png`; every evaluation: `evaluations.csv`.")
