#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Redraws the committed pictures of the sweeps and of the sensitivity study from the tables those
# runs committed (sweep.csv, points.csv), running no simulation: `demcal sweep|sensitivity CONFIG
# -o DIR --redraw`. Each table is rewritten with its numbers as read (the tables of runs before
# --redraw existed hold 6 significant digits; means and indices are recomputed from them), and
# each COMMAND file gets a line saying so. Usage from the repository root:
#   bash experiments/redraw.sh        (DEMCAL=<binary>, default ./build/release/demcal)
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
stamp="$(date -u +%F), $("$DEMCAL" --version | head -1)"
for d in sweep_mu_r sweep_mu_s size_d20 size_d45; do
  res=results/lifting_cylinder/$d
  "$DEMCAL" sweep "experiments/lifting_cylinder/$d.toml" -o "$res" --redraw
  echo "pictures redrawn: $DEMCAL sweep experiments/lifting_cylinder/$d.toml -o $res --redraw  # via bash experiments/redraw.sh, $stamp" >> "$res/COMMAND"
done
res=results/sensitivity/aor_morris
"$DEMCAL" sensitivity experiments/sensitivity/aor_morris.toml -o "$res" --redraw
echo "pictures redrawn: $DEMCAL sensitivity experiments/sensitivity/aor_morris.toml -o $res --redraw  # via bash experiments/redraw.sh, $stamp" >> "$res/COMMAND"
