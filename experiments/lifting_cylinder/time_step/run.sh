#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The time-step check of the default calibration's protocol (sweep.toml here): the angle of repose
# at mu_r = 0.2 with the time step at 0.2 / 0.3 / 0.4 / 0.5 of the Rayleigh time, 4 seeds each, the
# wall time of one seed's lift and rest on one core and each point's particle-steps. Writes results/lifting_cylinder/time_step.md.
# Usage from the repository root: bash experiments/lifting_cylinder/time_step/run.sh
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
rm -rf out/time_step
"$DEMCAL" sweep experiments/lifting_cylinder/time_step/sweep.toml -o out/time_step | tee out/time_step.terminal.txt
python3 experiments/lifting_cylinder/time_step/table.py out/time_step/sweep.csv \
  "bash experiments/lifting_cylinder/time_step/run.sh   # $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version)" \
  out/time_step.terminal.txt > results/lifting_cylinder/time_step.md
cp out/time_step/sweep.csv results/lifting_cylinder/time_step_sweep.csv
cat results/lifting_cylinder/time_step.md
