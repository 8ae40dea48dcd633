#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Instructions per particle-step of two demcal builds on the standard scene, per function of the
# step, counted by valgrind's cachegrind: repeatable to the instruction for the same binary and
# input whatever else the machine is doing, where this VM's timings scatter by 1.5-2x (a count is
# not a time: it says what a change removed, the interleaved timings of bench/two_builds.sh say
# what that is worth). Clones x86-64 and x86-64-v3 (valgrind 3.19 has no AVX-512, so
# DEMCAL_ISA=x86-64-v4 is refused under it). Writes the Markdown table to stdout.
#   bash bench/instructions.sh A/demcal B/demcal [label_A label_B] > results/bench/<name>.md
# STEPS (60) steps of the cached settled slab (bench/clones.sh makes out/bench_clones/cache); the
# count divides by 20000 x (STEPS + 1) (`demcal bench` evaluates the forces once before it times).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: $0 A_demcal B_demcal [label_A label_B]" >&2; exit 2; }
a=$1 b=$2 la=${3:-A} lb=${4:-B}
STEPS=${STEPS:-60}
command -v valgrind > /dev/null || { echo "$0: needs valgrind (apt-get install valgrind)" >&2; exit 2; }
slab=$(ls out/bench_clones/cache/standard_slab_n20000_*.h5 2> /dev/null | head -1)
[ -n "$slab" ] || { echo "$0: needs the cached slab (bash bench/clones.sh makes it)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
n=$((20000 * (STEPS + 1)))
# one build, one clone: "function instructions-per-particle-step" lines, the step's functions only
count() {
  local bin=$1 isa=$2 out=$tmp/cg.$RANDOM
  DEMCAL_ISA=$isa valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file="$out" \
    "$bin" bench --from "$slab" --steps "$STEPS" -t 1 > "$tmp/log" 2>&1 || {
    echo "$0: $bin under valgrind with DEMCAL_ISA=$isa failed:" >&2
    tail -5 "$tmp/log" >&2
    exit 1
  }
  grep -q "particle_steps_per_second" "$tmp/log" || { echo "$0: $bin printed no rate" >&2; exit 1; }
  cg_annotate "$out" | awk -v n="$n" '
    /demcal::/ {
      v = $1; gsub(",", "", v)
      name = ""
      if ($0 ~ /Simulation::contact_forces|forces::pair_overlaps|forces::pair_contacts/)
        name = "pairs: overlap test, gather, scatter"
      else if ($0 ~ /_law_batch_/) name = "walls: the law in lanes"
      else if ($0 ~ /_batch_/) name = "pairs: the law in lanes"
      else if ($0 ~ /Simulation::wall_forces|forces::wall_contacts|demcal::wall_touch/)
        name = "walls: touch test, geometry, scatter"
      else if ($0 ~ /Simulation::step|forces::kick_drift|forces::half_kick|forces::start_forces/)
        name = "integration, forces reset"
      if (name != "") s[name] += v
    }
    END { for (k in s) printf "%s\t%.1f\n", k, s[k] / n }'
}
declare -A C
for isa in x86-64 x86-64-v3; do
  for side in a b; do
    bin=${!side}
    while IFS=$'\t' read -r name v; do C[$side.$isa.$name]=$v; done < <(count "$bin" "$isa")
  done
done
va=$("$a" --version 2> /dev/null | head -1 || true)
vb=$("$b" --version 2> /dev/null | head -1 || true)
echo "Made by \`bash bench/instructions.sh <A>/demcal <B>/demcal $la $lb\` (STEPS=$STEPS) on $(date +%F), valgrind $(valgrind --version | sed 's/valgrind-//')."
echo "A = $la ($va), B = $lb ($vb)."
echo "Instructions per particle-step (valgrind --tool=cachegrind, Ir), the standard scene (\`demcal bench --from $slab --steps $STEPS -t 1\`), by part of the step, each the sum of its functions (pairs: Simulation::contact_forces, forces::pair_overlaps, forces::pair_contacts; walls: Simulation::wall_forces, forces::wall_contacts, wall_touch; the laws: the clones of *_batch and *_law_batch; integration: Simulation::step, forces::kick_drift, half_kick, start_forces)."
echo
echo "| part of the step | x86-64: A | x86-64: B | B / A | x86-64-v3: A | x86-64-v3: B | B / A |"
echo "|---|---|---|---|---|---|---|"
names=("pairs: overlap test, gather, scatter" "pairs: the law in lanes" "walls: touch test, geometry, scatter"
  "walls: the law in lanes" "integration, forces reset")
declare -A T
for name in "${names[@]}"; do
  row="| $name"
  for isa in x86-64 x86-64-v3; do
    x=${C[a.$isa.$name]:-0} y=${C[b.$isa.$name]:-0}
    T[a.$isa]=$(awk -v s="${T[a.$isa]:-0}" -v x="$x" 'BEGIN{print s + x}')
    T[b.$isa]=$(awk -v s="${T[b.$isa]:-0}" -v y="$y" 'BEGIN{print s + y}')
    row+=" | $x | $y | $(awk -v x="$x" -v y="$y" 'BEGIN{ if (x > 0) printf "%.3f", y / x; else print "-" }')"
  done
  echo "$row |"
done
row="| the step, these parts in all"
for isa in x86-64 x86-64-v3; do
  x=${T[a.$isa]} y=${T[b.$isa]}
  row+=" | $x | $y | $(awk -v x="$x" -v y="$y" 'BEGIN{ printf "%.3f", y / x }')"
done
echo "$row |"
