#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Produces results/sinkhole_trapdoor/ensembles/<name>/: a sinkhole case run as an ensemble of
# realisations (experiments/sinkhole_trapdoor/ensembles/<name>.toml). Resumable: a finished
# realisation is read back, an interrupted one continues.
#   bash experiments/sinkhole_trapdoor/ensembles/make_results.sh [name ...]   (default: loose_dt1_x3)
#   DEMCAL=path  runs another build (e.g. a copy, while rebuilding)
set -euo pipefail
cd "$(dirname "$0")/../../.."
demcal=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(loose_dt1_x3)
for n in "${names[@]}"; do
  out=out/sinkhole/ensembles/$n
  res=results/sinkhole_trapdoor/ensembles/$n
  mkdir -p $out $res
  start=$(date +%s)
  $demcal run experiments/sinkhole_trapdoor/ensembles/$n.toml -o $out | tee $out/terminal.txt
  cp $out/ensemble.* $out/ensemble_*.png $out/ensemble_*.pdf $out/ensemble_series.csv $out/terminal.txt $res/
  for d in $out/seed_*; do
    mkdir -p $res/$(basename $d)
    cp $d/summary.toml $d/series.csv $res/$(basename $d)/
  done
  echo "bash experiments/sinkhole_trapdoor/ensembles/make_results.sh $n  (demcal run experiments/sinkhole_trapdoor/ensembles/$n.toml -o $out; $($demcal --version | cut -d' ' -f1), $(date -u +%F), $(nproc) cores, $(( $(date +%s) - start )) s)" > $res/COMMAND
done
