#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The evaluation log's append cost at 50, 500 and 5,000 entries and 5,000 appends with the merge at
# close (bench/evaluation_log.bench.cpp); writes results/bench/evaluation_log.md.
#   bash bench/evaluation_log.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/release/demcal_microbench ] || bash scripts/setup
out=results/bench/evaluation_log.md
cmd="./build/release/demcal_microbench --benchmark_filter=EvaluationLog --benchmark_repetitions=5 --benchmark_report_aggregates_only=true"
{
  echo "# Evaluation log: the cost of an append"
  echo
  echo "Made by \`bash bench/evaluation_log.sh\` on $(date -u +%Y-%m-%d), $(nproc) cores, demcal $(./build/release/demcal --version)."
  echo "Each append writes one journal record (issue 13, item 2); before, every append rewrote the whole"
  echo "HDF5 file (27 ms at 250 entries, 0.4-0.6 s at 1,500). The 5,000-append run includes the one merge into"
  echo "the HDF5 file at close. Medians of 5 repetitions."
  echo
  echo "\`$cmd\`"
  echo '```'
  $cmd 2>/dev/null | grep -E "median|Benchmark"
  echo '```'
} > "$out"
echo "wrote $out"
cat "$out"
