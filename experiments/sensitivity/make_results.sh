#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Produces results/sensitivity/aor_morris/: Morris screening of the angle of repose on the reduced
# lifting cylinder (30 simulations, about 45 min on 2 cores). Resumable: re-run after a kill.
#   bash experiments/sensitivity/make_results.sh
#   DEMCAL=path  runs another build (e.g. a copy, while rebuilding)
#   MPIRUN="mpirun -np 2"  distributes the points over MPI ranks instead of threads
set -euo pipefail
cd "$(dirname "$0")/../.."
demcal=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
out=out/sensitivity_aor_morris
res=results/sensitivity/aor_morris
resume=""
[ -e $out/sensitivity.log.h5 ] && resume=--resume
mkdir -p $out $res
${MPIRUN:-} $demcal sensitivity experiments/sensitivity/aor_morris.toml -o $out $resume | tee -a $out/terminal.txt
for f in sensitivity.md points.csv morris.csv morris.png morris.pdf sobol.png sobol.pdf surrogate.csv sensitivity.log.h5 terminal.txt; do
  [ -e $out/$f ] && cp $out/$f $res/
done
echo "bash experiments/sensitivity/make_results.sh  (demcal sensitivity experiments/sensitivity/aor_morris.toml -o $out)" > $res/COMMAND
