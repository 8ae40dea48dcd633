#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Produces results/scaling/<case>/: the particle-scaling study (S = 4, 3, 2) of the sinkhole cases
# named (default: loose_dt1 dense_dt1 loose_dt2 dense_dt2). Each factor's run is resumable and a finished one
# is re-used: re-run after a kill.
#   bash experiments/scaling/make_results.sh [case ...]
#   DEMCAL=path  runs another build (e.g. a copy, while rebuilding)
#   THREADS=N    each run on N threads (default: the case's, else all cores; the bits depend on it)
set -euo pipefail
cd "$(dirname "$0")/../.."
demcal=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(loose_dt1 dense_dt1 loose_dt2 dense_dt2)
for c in "${cases[@]}"; do
  out=out/scaling/$c
  res=results/scaling/$c
  mkdir -p $out $res
  $demcal scaling experiments/scaling/$c.toml -o $out ${THREADS:+-t "$THREADS"} | tee $out/terminal.txt
  rm -f $res/*.png $res/*.pdf  # pictures an earlier version drew and this one does not
  cp $out/scaling.md $out/scaling.csv $out/*.png $out/*.pdf $out/terminal.txt $res/
  for s in S2 S3 S4; do
    [ -d $out/$s ] || continue
    mkdir -p $res/$s
    cp $out/$s/summary.toml $out/$s/series.csv $res/$s/
  done
  echo "${THREADS:+THREADS=$THREADS }bash experiments/scaling/make_results.sh $c  (demcal scaling experiments/scaling/$c.toml -o $out${THREADS:+ -t $THREADS}; $($demcal --version | cut -d' ' -f1), $(date -u +%F), $(nproc) cores)" > $res/COMMAND
done
