#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The paper's campaign (experiments/paper/campaign.toml) and what of it is committed:
# results/paper/ (REPORT.md, REPORT.pdf, verdicts.toml, campaign_log.csv, the pictures the report
# shows), and each case's and scaling study's ensemble tables, series and pictures under
# results/paper/cases/ and results/paper/scaling/ (every realisation's summary.toml and series.csv;
# its fields, packings and snapshots stay in out/paper), and, once every ensemble is finished,
# results/sinkhole_trapdoor/ and results/scaling/ from them (experiments/sinkhole_trapdoor/from_campaign.sh).
# Resumable: run it again after a kill.
#   bash experiments/paper/make_results.sh            (DEMCAL=<binary>, default ./build/release/demcal)
#   bash experiments/paper/make_results.sh --report-only
#   OUT=<dir> bash experiments/paper/make_results.sh --report-only   (a copy of out/paper's summaries and
#     series while the campaign holds out/paper: its report from what had finished when it was copied)
set -euo pipefail
cd "$(dirname "$0")/../.."
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
out=${OUT:-out/paper}
res=results/paper
mkdir -p "$out" "$res"
"$DEMCAL" campaign experiments/paper/campaign.toml -o "$out" "$@" 2>&1 | tee -a "$out/terminal.txt"
cp "$out/REPORT.md" "$out/REPORT.pdf" "$out/verdicts.toml" "$out/campaign_log.csv" "$out/cases.md" "$res/"
rm -rf "$res/pictures" && cp -r "$out/pictures" "$res/pictures"
for part in cases scaling; do
  [ -d "$out/$part" ] || continue
  (cd "$out" && find "$part" \( -name 'ensemble*' -o -name 'scaling*' -o -name 'z_over_Dt*' -o -name 'w_*' \
      -o -path '*/seed_*/summary.toml' -o -path '*/seed_*/series.csv' \) -type f) |
    while read -r f; do mkdir -p "$res/$(dirname "$f")" && cp "$out/$f" "$res/$f"; done
done
[ -d "$out/calibration" ] && mkdir -p "$res/calibration" && cp "$out/calibration/result.toml" "$res/calibration/"
echo "bash experiments/paper/make_results.sh $*  (demcal campaign experiments/paper/campaign.toml -o $out; $("$DEMCAL" --version | cut -d' ' -f1), $(date -u +%F), $(nproc) cores)" > "$res/COMMAND"
# results/sinkhole_trapdoor/ and results/scaling/ from the same ensembles, once all are finished
# (their READMEs read the whole campaign); from_campaign.sh alone copies what has finished
if grep -q '^\*\*\([0-9]*\) of the \1 ensembles are complete\*\*' "$out/REPORT.md"; then
  bash experiments/sinkhole_trapdoor/from_campaign.sh "$out"
else
  echo "make_results.sh: the campaign is not complete: results/sinkhole_trapdoor and results/scaling left as they were"
  echo "  (bash experiments/sinkhole_trapdoor/from_campaign.sh $out copies the ensembles that have finished)"
fi
