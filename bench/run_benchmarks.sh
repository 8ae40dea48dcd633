#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# demcal bench on the standard scene (20,000 spheres of 1.8-3.0 mm, quasi-2D slab and 3-D box) on
# 1 and 2 threads; writes results/bench/demcal_bench.md with the command lines and their output.
#   bash bench/run_benchmarks.sh        (first run settles and caches the packings: ~5 min)
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/release/demcal ] || bash scripts/setup
out=results/bench/demcal_bench.md
mkdir -p results/bench
cpu=$(lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2}')
{
  echo "# demcal bench: the standard scene"
  echo
  echo "Made by \`bash bench/run_benchmarks.sh\` on $(date -u +%Y-%m-%d), $cpu, $(nproc) cores, demcal $(./build/release/demcal --version)."
  echo "Targets (issue: DEM core): 10 M particle-steps/s on one core, 16 M on two (twice LIGGGHTS 3.8 per core)."
  echo
  for geom in "" "--3d"; do
    for t in 1 2; do
      cmd="./build/release/demcal bench --particles 20000 --steps 3000 --threads $t $geom"
      ./build/release/demcal bench --particles 20000 --steps 1 --threads $t $geom > /dev/null  # settle + cache once
      echo "\`$cmd\`"
      echo '```'
      $cmd | grep -v "^settl"
      echo '```'
      echo
    done
  done
} > "$out"
echo "wrote $out"
cat "$out"
