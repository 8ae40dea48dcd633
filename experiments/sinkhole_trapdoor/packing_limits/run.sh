#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The void ratios the sinkhole box can reach: frictionless and rough preparation, with flat faces
# or a periodic thickness, with and without plate compaction. Usage from the repository root:
#   bash experiments/sinkhole_trapdoor/packing_limits/run.sh > results/sinkhole_trapdoor/packing_limits.md
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
echo "# Void ratios the sinkhole box reaches (D_t = 50 mm, 300 x 7.5 mm, spheres 1.8-3.0 mm)"
echo
echo "Made by \`bash experiments/sinkhole_trapdoor/packing_limits/run.sh\` on $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version)."
echo "Core region: clear of the side walls, floor and surface by 2 d_max, across the whole thickness; whole layer: the box up to its mean surface."
echo
echo "| config | thickness | prep friction (sliding = rolling) | compaction | particles | e core | e whole layer | wall s |"
echo "|---|---|---|---|---|---|---|---|"
for f in experiments/sinkhole_trapdoor/packing_limits/*.toml; do
  n=$(basename "$f" .toml)
  "$DEMCAL" run "$f" --packing-only -q >&2
  s=out/sinkhole/packing_limits/$n/packing_summary.toml
  get() { grep "^$1 = " "$s" | head -1 | sed 's/^[^=]*= //; s/"//g'; }
  th=$( [ "$(get periodic_y)" = true ] && echo periodic || echo "flat faces")
  printf '| %s | %s | %s | %s | %s | %.3f | %.3f | %.0f |\n' "$n" "$th" "$(get prep_friction)" "$(get compaction)" \
    "$(get particles)" "$(get void_ratio_core)" "$(get void_ratio_whole_layer)" "$(get packing_wall_s)"
done
