#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Speed of one evaluation of the main job's test (issue 15, item 7: one seed's lift and rest from a
# saved packing, D = H = 30 mm, under 75 s on one core). A sweep of four rolling frictions on seed 1,
# one evaluation at a time on one thread: the first point makes the packing (fill and settle), the
# other three re-use it, so their wall times are the lift and rest alone. Run it on a quiet machine.
#   bash experiments/lifting_cylinder/bench/run.sh [DEMCAL_BINARY]
# Writes results/lifting_cylinder/evaluation_speed.md (about 5 minutes).
set -eu
root=$(cd "$(dirname "$0")/../../.." && pwd)
D=$(realpath "${1:-${DEMCAL:-$(command -v "$root/build/release/demcal" || command -v demcal)}}")
work=$root/out/bench_evaluation
rm -rf "$work" && mkdir -p "$work"
# the main job's [test] table, then one seed, one evaluation at a time, and the sweep
sed -n '/^\[test\]/,/^\[evaluation\]/p' "$root/experiments/lifting_cylinder/calibrate_mu_r.toml" | sed '$d' > "$work/study.toml"
cat >> "$work/study.toml" <<'T'
[evaluation]
seeds = [1]
estimator = "silhouette"
threads_per_run = 1
parallel_runs = 1
[sweep]
[[sweep.axis]]
parameter = "rolling_friction"
values = [0.2, 0.15, 0.25, 0.3]
T
start=$(date +%s)
"$D" sweep "$work/study.toml" -o "$work/out" -q | tee "$work/terminal.txt"
wall=$(( $(date +%s) - start ))
csv=$work/out/sweep.csv
{
  echo "# One evaluation of the main job's test: wall time on one core"
  echo
  echo "Made by \`bash experiments/lifting_cylinder/bench/run.sh\` on $(date -u +%Y-%m-%d), demcal $("$D" --version | head -1),"
  echo "$(nproc) cores, one evaluation at a time on one thread. The test of \`calibrate_mu_r.toml\` (D = H = 30 mm,"
  echo "S = 3, lift 8 mm/s, time step 0.3 of the Rayleigh time), seed 1. The first point makes the packing"
  echo "(fill and settle) and runs it; the other three re-use that packing, so their time is one seed's lift"
  echo "and rest from a saved packing. Whole sweep: ${wall} s."
  echo
  echo "| point | rolling friction | AoR (deg) | wall (s) | M particle-steps/s | what it ran |"
  echo "|---|---|---|---|---|---|"
  # the rate of each point from its line in the terminal output (its lift and rest over its wall time)
  sed -nE 's/.*\[([0-9]+)\/[0-9]+\] point.* \(([0-9.]+) M\/s\).*/\1 \2/p' "$work/terminal.txt" > "$work/rates.txt"
  awk -F, 'NR == FNR {rate[$1] = $2; next} FNR > 1 {printf "| %d | %s | %.2f | %.1f | %s | %s |\n", FNR - 1, $1, $2, $NF, rate[FNR - 1], FNR == 2 ? "fill, settle, lift, rest" : "lift, rest (packing re-used)"}' FS=' ' "$work/rates.txt" FS=, "$csv"
  echo
  tail -n +3 "$csv" | awk -F, '{print $NF}' | sort -n |
    awk '{w[++n] = $1} END {printf "Lift and rest from a saved packing: median %.1f s over %d evaluations (min %.1f, max %.1f); the target is under 75 s.\n", w[int((n + 1) / 2)], n, w[1], w[n]}'
  # issue 29 item 2: the small scene's rate per particle against the standard scene's, same build, one thread
  slab=$(ls "$root"/out/bench_clones/cache/standard_slab_n20000_*.h5 2> /dev/null | head -1 || true)
  if [ -n "$slab" ]; then
    std=$("$D" bench --from "$slab" --steps 2000 -t 1 | sed -nE 's/^particle_steps_per_second: ([0-9.e+]+)/\1/p')
    tail -n +2 "$work/rates.txt" | awk '{print $2}' | sort -g | awk -v s="$std" '{r[++n] = $1} END {
      m = r[int((n + 1) / 2)]; printf "Its rate: median %.2f M particle-steps/s over the %d re-used packings, against %.2f M on the standard scene (`demcal bench --from <the cached 20,000-sphere slab> --steps 2000 -t 1`, run just after): %.0f %% (issue 29 asks for at least 80 %%).\n", m, n, s / 1e6, 100 * m * 1e6 / s }'
  fi
} > "$root/results/lifting_cylinder/evaluation_speed.md"
cat "$root/results/lifting_cylinder/evaluation_speed.md"
