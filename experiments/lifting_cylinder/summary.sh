#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Writes results/lifting_cylinder/README.md: the tables of the two sweeps (Fig. 4 of the paper),
# the default calibration's result and the size table, from what make_results.sh and
# size_table.sh left in results/lifting_cylinder/.
#   bash experiments/lifting_cylinder/summary.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
res=results/lifting_cylinder
table() {  # csv parameter-name
  echo "| $2 | AoR mean (deg) | standard error (deg) | seed 1 (deg) | seed 2 (deg) | wall time (s) |"
  echo "|---|---|---|---|---|---|"
  awk -F, 'NR > 1 { printf "| %s | %.2f | %.2f | %.2f | %.2f | %.0f |\n", $1, $2, $3, $6, $7, $9 }' "$1"
}
{
  echo "# Lifting-cylinder angle of repose: sweeps, the default calibration, size convergence"
  echo
  echo "Made by \`bash experiments/lifting_cylinder/make_results.sh\` (the runs), \`size_table.sh\` and"
  echo "\`summary.sh\` (this page) on this 2-core machine; each folder's COMMAND file holds the command that"
  echo "made it, terminal.txt what it printed. Reduced test: D = H = 30 mm, sand 0.6-1.0 mm x 3, lift 8 mm/s,"
  echo "silhouette estimator (side view), seeds 1 and 2, the fill settled with mu = 0.4, mu_r = 0.3 and the"
  echo "packing re-used for every point (lifting_cylinder.hpp says why). The sweeps and the size study hold the"
  echo "walls at mu = 0.4, mu_r = 0.3 (they name both keys); the default calibration and the calibration to a"
  echo "photograph use walls of the grains' own material (issue 15), so their angles are not those of the"
  echo "sweep at the same mu_r."
  echo
  echo "## AoR against mu_s, mu_r = 0 between grains (Fig. 4a): sweep_mu_s/sweep.png"
  echo
  table $res/sweep_mu_s/sweep.csv mu_s
  echo
  echo "## AoR against mu_r, mu_s = 0.4 (Fig. 4b): sweep_mu_r/sweep.png"
  echo
  table $res/sweep_mu_r/sweep.csv mu_r
  echo
  echo "## The default calibration (README command 1): calibrate_mu_r/"
  echo
  # the run's context (when and how it was made, what changed), written beside it by hand
  if [ -f $res/calibrate_mu_r/NOTES.md ]; then cat $res/calibrate_mu_r/NOTES.md; echo; fi
  echo '```'
  grep -v '^    \.\.\.' $res/calibrate_mu_r/terminal.txt
  echo '```'
  echo
  if [ -f $res/calibrate_from_photo/terminal.txt ]; then
    echo "## The calibration to a photograph: calibrate_from_photo/"
    echo
    echo "The target is measured on \`experiments/lifting_cylinder/photo/lab_pile.png\` (a synthetic photograph of a"
    echo "demcal pile, camera turned by 1 deg; the silhouette that camera sees: 36.83 deg)."
    echo
    if [ -f $res/calibrate_from_photo/NOTES.md ]; then cat $res/calibrate_from_photo/NOTES.md; echo; fi
    echo '```'
    grep -v '^    \.\.\.' $res/calibrate_from_photo/terminal.txt
    echo '```'
    echo
  fi
  if [ -f $res/calibrate_size_bridge/terminal.txt ]; then
    echo "## The bridge to the lab's size: calibrate_size_bridge/ (size_bridge.png)"
    echo
    if [ -f $res/calibrate_size_bridge/NOTES.md ]; then cat $res/calibrate_size_bridge/NOTES.md; echo; fi
    echo "| D (mm) | d_mean / D | AoR mean (deg) | standard error (deg) | seeds | wall time |"
    echo "|---|---|---|---|---|---|"
    dmean=$(awk -F' = ' '$1 == "d_mean" { print $2 }' $res/calibrate_size_bridge/result.toml)
    # the bridge's lines "  D = 45 mm: AoR 30.10 +- 0.88 deg over 2 seeds, 4m51s"
    grep -E '^  D = [0-9.]+ mm' $res/calibrate_size_bridge/terminal.txt |
      awk -v dm="$dmean" '{ gsub(":", "", $4); printf "| %s | %.4f | %s | %s | %s | %s |\n", $3, dm / ($3 / 1000), $6, $8, $11, $13 }'
    echo
    echo '```'
    grep -v '^    \.\.\.' $res/calibrate_size_bridge/terminal.txt
    echo '```'
    echo
  fi
  if [ -f $res/time_step.md ]; then
    echo "## The time step (time_step.md)"
    sed -n '2,$p' $res/time_step.md
    echo
  fi
  echo "## AoR against the size of the test (size_convergence.md)"
  sed -n '2,$p' $res/size_convergence.md
} > $res/README.md
echo "wrote $res/README.md"
