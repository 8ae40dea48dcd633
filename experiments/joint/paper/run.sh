#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The joint fit at the default size (issue 28 item 3). The lab, a twin made by demcal at mu_r = 0.31
# on lab seed 2004: one 30 mm lifting-cylinder pile (truth_cylinder.toml) and the paper's loose
# D_t/B = 1 box drained, rendered and measured by demcal's PIV (twin 4 of
# experiments/coverage/paper_twin.sh). Then three fits on the same grid, seeds 1-6 of both tests:
# both terms (joint.toml), the angle alone (aor_only.toml), the fields alone (piv_only.toml), each
# written into out/joint_paper/ with the lab pile's angle as its target. Results:
# results/joint/paper/. Resumable: a finished step is skipped, a fit continues from its log.
# About 1.5 h on 2 cores (the 30 mm cylinder's 6 seeds per candidate are most of it).
#   bash experiments/joint/paper/run.sh
set -euo pipefail
cd "$(dirname "$0")/../../.."
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
d=experiments/joint/paper
o=out/joint_paper
res=results/joint/paper
mkdir -p "$o" "$res"
t0=$(date +%s)
{
  # the lab pile
  [ -f $o/truth_cylinder/sweep.csv ] || "$DEMCAL" sweep $d/truth_cylinder.toml -q
  aor=$(python3 -c "import csv; print(next(csv.DictReader(open('$o/truth_cylinder/sweep.csv')))['aor_mean_deg'])")
  echo "the lab pile (mu_r = 0.31, seed 2004): AoR $aor deg"
  # the lab box, by paper_twin.sh's protocol
  sed -e "s|^rolling_friction = 0.3 .*|rolling_friction = 0.31|" -e "s|^seed = 2001|seed = 2004|" \
      -e "s|out/coverage/paper_twin/truth|$o/truth|" experiments/coverage/paper_twin/truth.toml > $o/truth.toml
  sed -e "s|out/coverage/paper_twin/piv|$o/piv|" experiments/coverage/paper_twin/piv.toml > $o/piv.toml
  [ -f $o/piv/frame_0004.csv ] || { "$DEMCAL" run $o/truth.toml -q; "$DEMCAL" piv $o/piv.toml > $o/piv.log; }
  for f in joint aor_only piv_only; do
    sed -e "s|^target = 29.0|target = $aor|" -e "s|\.\./\.\./\.\./out/joint_paper/piv/|piv/|g" $d/$f.toml > $o/$f.toml
    resume=""
    [ -f $o/$f/evaluations.csv ] && resume=--resume
    echo "\$ demcal calibrate $o/$f.toml $resume"
    /usr/bin/time -f "wall %e s" "$DEMCAL" calibrate $o/$f.toml $resume
  done
} 2>&1 | tee -a $o/terminal.txt
for f in joint aor_only piv_only; do
  mkdir -p "$res/$f"
  cp $o/$f/result.toml $o/$f/evaluations.csv "$res/$f/"
  cp $o/$f/*.png $o/$f/*.pdf "$res/$f/" 2>/dev/null || true
done
cp $o/terminal.txt $o/truth_cylinder/sweep.csv "$res/"
python3 $d/table.py "$res" > "$res/README.md"
echo "bash experiments/joint/paper/run.sh   # $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version), $(( $(date +%s) - t0 )) s" > "$res/COMMAND"
