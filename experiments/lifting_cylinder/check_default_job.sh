#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Runs the default job (`demcal calibrate`, the embedded calibrate_mu_r.toml) and compares its
# result.toml and evaluations.csv with the committed ones in results/lifting_cylinder/calibrate_mu_r/:
# result.toml must be equal but for its first line (the version), evaluations.csv but for the
# wall times (its last column). Writes the verdict to results/lifting_cylinder/calibrate_mu_r/reproduced.md.
#   bash experiments/lifting_cylinder/check_default_job.sh
#   DEMCAL=path  runs another build (e.g. a copy, while rebuilding)
set -euo pipefail
cd "$(dirname "$0")/../.."
demcal=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
ref=results/lifting_cylinder/calibrate_mu_r
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
start=$(date +%s)
"$demcal" calibrate -o "$out/job" -q > "$out/terminal.txt"
wall=$(( $(date +%s) - start ))
same_result=no; same_evaluations=no
diff <(tail -n +2 $ref/result.toml) <(tail -n +2 "$out/job/result.toml") > "$out/result.diff" && same_result=yes
diff <(awk -F, '{NF=NF-1; print}' OFS=, $ref/evaluations.csv) <(awk -F, '{NF=NF-1; print}' OFS=, "$out/job/evaluations.csv") \
  > "$out/evaluations.diff" && same_evaluations=yes
{
  echo "# The default job, reproduced"
  echo
  echo "Made by \`bash experiments/lifting_cylinder/check_default_job.sh\` with $("$demcal" --version | cut -d" " -f1) on $(date -u +%F), $(nproc) cores, ${wall} s."
  echo
  echo "- result.toml equal to the committed one but for the version line: **$same_result**"
  echo "- evaluations.csv equal but for the wall times: **$same_evaluations**"
  [ $same_result = yes ] || { echo; echo '```'; head -40 "$out/result.diff"; echo '```'; }
  [ $same_evaluations = yes ] || { echo; echo '```'; head -40 "$out/evaluations.diff"; echo '```'; }
} > $ref/reproduced.md
cat $ref/reproduced.md
[ $same_result = yes ] && [ $same_evaluations = yes ]
