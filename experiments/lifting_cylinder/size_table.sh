#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Writes results/lifting_cylinder/size_convergence.md from the size runs of make_results.sh
# (D = 20 and 45 mm: out/size_d20, out/size_d45; D = 30 mm: the mu_r = 0.3 point of out/sweep_mu_r),
# all at mu_s = 0.4, mu_r = 0.3, the same seeds and estimator.
#   bash experiments/lifting_cylinder/size_table.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
out=results/lifting_cylinder/size_convergence.md
row() {  # D(mm) csv line-number pile
  local d=$1 csv=$2 line=$3 pile=$4
  local n
  n=$(h5ls "$pile/particles/id" | sed -E 's/.*\{([0-9]+)\}.*/\1/')
  awk -F, -v d="$d" -v n="$n" -v l="$line" 'NR == l + 1 {
    printf "| %s | %s | %.2f | %.2f | %.2f | %.2f, %.2f | %.0f |\n", d, n, $2, $3, $4, $6, $7, $9 }' "$csv"
}
{
  echo "# Lifting-cylinder angle of repose against the test's size"
  echo
  echo "Made by \`bash experiments/lifting_cylinder/size_table.sh\` from the runs of"
  echo "\`bash experiments/lifting_cylinder/make_results.sh\` (configs \`experiments/lifting_cylinder/size_d20.toml\`,"
  echo "\`sweep_mu_r.toml\` (its mu_r = 0.3 point) and \`size_d45.toml\`), on this 2-core machine, $(date -u +%Y-%m-%d)."
  echo "D = H (fill height), sand 0.6-1.0 mm scaled x3 (1.8-3.0 mm), mu_s = 0.4, mu_r = 0.3 (grains and walls),"
  echo "lift 8 mm/s, silhouette estimator, seeds 1 and 2, each run on one thread, the two side by side."
  echo "Particle count: seed 1, in the final pile. Wall time: the evaluation (both seeds), packings made."
  echo
  echo "| D = H (mm) | particles | AoR mean (deg) | standard error (deg) | sd over seeds (deg) | seeds 1, 2 (deg) | wall time (s) |"
  echo "|---|---|---|---|---|---|---|"
  row 20 out/size_d20/sweep.csv 1 out/size_d20/piles/point1.h5
  row 30 out/sweep_mu_r/sweep.csv 4 out/sweep_mu_r/piles/point4.h5
  row 45 out/size_d45/sweep.csv 1 out/size_d45/piles/point1.h5
} > "$out"
echo "wrote $out"
