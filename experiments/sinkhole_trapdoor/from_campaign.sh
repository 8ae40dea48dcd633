#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# results/sinkhole_trapdoor/ and results/scaling/ re-made from the paper's campaign (issue 27 item 6:
# every case and every particle scale an ensemble, experiments/paper/campaign.toml), from what the
# campaign has finished:
#   - results/sinkhole_trapdoor/cases.md: the campaign's table of the six cases (mean and 95 %
#     interval of every measure over the realisations), once all six are finished;
#   - results/sinkhole_trapdoor/<case>/: the ensemble's tables (ensemble.md: each realisation's
#     values) and pictures (mean and band against T), and in first_realisation/ the pictures of its
#     first realisation (one packing's fields, strains and force networks: what a single run shows);
#   - results/scaling/<case>/: the scaling study's tables and pictures, and each factor's ensemble
#     tables (S2/, S3/, S4/).
# An ensemble the campaign has not finished is listed and its folder left as it was.
#   bash experiments/sinkhole_trapdoor/from_campaign.sh [CAMPAIGN_DIR]     (default out/paper)
# RESULTS=<dir> writes under another root than results/ (a check of the script).
set -euo pipefail
cd "$(dirname "$0")/../.."
camp=${1:-out/paper}
root=${RESULTS:-results}
[ -f "$camp/cases.md" ] || {
  echo "from_campaign.sh: $camp/cases.md not found: run the campaign first (bash experiments/paper/make_results.sh)" >&2
  exit 2
}
version=$(grep -o 'demcal [0-9][^)]*' "$camp/cases.md" | head -1 | cut -d' ' -f2)
stamp="demcal campaign experiments/paper/campaign.toml -o $camp   # demcal $version; copied by bash experiments/sinkhole_trapdoor/from_campaign.sh $camp, $(date -u +%F)"
missing=()

mkdir -p "$root/sinkhole_trapdoor"
for c in loose_dt1 dense_dt1 loose_dt2 dense_dt2 loose_dt3 dense_dt3; do
  d=$camp/cases/$c
  if [ ! -f "$d/ensemble.toml" ]; then missing+=("$c") && continue; fi
  res=$root/sinkhole_trapdoor/$c
  mkdir -p "$res"
  # what the single-realisation runs left (their pictures now come from the first realisation)
  rm -rf "$res"/*.png "$res"/*.pdf "$res/summary.toml" "$res/series.csv" "$res/terminal.txt" "$res/first_realisation"
  cp "$d"/ensemble* "$res/"
  first=$(find "$d" -maxdepth 1 -name 'seed_*' -type d | sort | head -1)
  mkdir -p "$res/first_realisation"
  cp "$first"/*.png "$first"/*.pdf "$first/summary.toml" "$first/series.csv" "$res/first_realisation/"
  echo "$stamp  (first_realisation/: $(basename "$first"))" > "$res/COMMAND"
done

cases_done=$((6 - ${#missing[@]}))
if [ "$cases_done" -eq 6 ]; then
  cp "$camp/cases.md" "$root/sinkhole_trapdoor/cases.md"
else
  echo "from_campaign.sh: $cases_done of the six cases finished: $root/sinkhole_trapdoor/cases.md left as it was"
fi

for s in loose_dt1 dense_dt1 loose_dt2 dense_dt2; do
  d=$camp/scaling/$s
  if [ ! -f "$d/scaling.md" ]; then missing+=("scaling/$s") && continue; fi
  res=$root/scaling/$s
  mkdir -p "$res"
  rm -rf "$res"/S[0-9]* "$res"/*.png "$res"/*.pdf "$res"/*.csv "$res"/*.md "$res"/terminal*.txt
  (cd "$d" && find . -maxdepth 1 -type f \( -name 'scaling*' -o -name 'w_*' -o -name 'z_over_Dt*' \)) |
    while read -r f; do cp "$d/$f" "$res/"; done
  for S in "$d"/S[0-9]*; do
    [ -d "$S" ] || continue
    mkdir -p "$res/$(basename "$S")"
    find "$S" -maxdepth 1 -type f -name 'ensemble*' -exec cp {} "$res/$(basename "$S")/" \;
  done
  echo "$stamp" > "$res/COMMAND"
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "from_campaign.sh: not finished in $camp (their folders left as they were): ${missing[*]}"
else
  echo "from_campaign.sh: every case and scaling study copied from $camp"
fi
