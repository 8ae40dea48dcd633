#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Two demcal builds side by side on the DEM scenes, interleaved (A B A B ...) so that this VM's slow
# spells fall on both alike: particle-steps per second on the standard scene (the cached settled
# 20,000-sphere slab, from rest) and on a sinkhole drainage (the loose D_t/B = 1 case's packing,
# gate opened), each on 1 and 2 threads; medians of ROUNDS (5) rounds, and whether the two give the
# same bits (`demcal bench`'s state hash). Writes the Markdown table to stdout.
#   bash bench/two_builds.sh A/demcal B/demcal [label_A label_B] > results/bench/<name>.md
# LOAD=1 runs the one-thread rows beside a second one-thread run (A's drainage, over and over, on
# the other core), as a campaign runs two realisations at once; the two-thread rows are left out.
# Needs out/bench_clones/cache (bench/clones.sh makes it) and out/sinkhole/loose_dt1/packing.h5
# (`demcal run experiments/sinkhole_trapdoor/loose_dt1.toml --packing-only` makes it).
# SCENES="..." runs only those of standard, drain and lab.
# LAB=<packing.h5> adds the lab's 100 mm lifting cylinder (issue 29 item 4), its lift from the
# settled pile (`demcal bench --from LAB --lift cylinder --steps 1000`): the packing the lab-size run
# saves in out/lab_size_rf05/packings/ (`CFG=experiments/lifting_cylinder/lab_size/lab_size_rf05.toml
# bash experiments/lifting_cylinder/lab_size/run.sh`, stopped once its packing is written).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: $0 A_demcal B_demcal [label_A label_B]" >&2; exit 2; }
a=$1 b=$2 la=${3:-A} lb=${4:-B}
ROUNDS=${ROUNDS:-5}
slab=$(ls out/bench_clones/cache/standard_slab_n20000_*.h5 2> /dev/null | head -1)
drain=out/sinkhole/loose_dt1/packing.h5
LAB=${LAB:-}
scenes=(standard drain)
if [ -n "$LAB" ]; then
  [ -f "$LAB" ] || { echo "$0: LAB=$LAB: no such file (a lab-size packing, see the header)" >&2; exit 2; }
  scenes+=(lab)
fi
if [ -n "${SCENES:-}" ]; then  # SCENES="lab" (say): only these of standard, drain, lab
  read -r -a scenes <<< "$SCENES"
  for s in "${scenes[@]}"; do
    case $s in standard | drain) ;; lab) [ -n "$LAB" ] || { echo "$0: SCENES=lab needs LAB=" >&2; exit 2; } ;;
      *) echo "$0: SCENES: unknown scene '$s' (standard, drain, lab)" >&2; exit 2 ;; esac
  done
fi
LOAD=${LOAD:-0}
# only what the scenes asked for (and LOAD=1's drainage) must be there
for s in "${scenes[@]}"; do
  case $s in standard) [ -n "$slab" ] || { echo "$0: needs the cached slab (see the header)" >&2; exit 2; } ;; esac
  case $s in drain) [ -f "$drain" ] || { echo "$0: needs $drain (see the header)" >&2; exit 2; } ;; esac
done
[ "$LOAD" != 1 ] || [ -f "$drain" ] || { echo "$0: LOAD=1 needs $drain (see the header)" >&2; exit 2; }
threads=(1 2)
load_pid=
if [ "$LOAD" = 1 ]; then
  threads=(1)
  stop=$(mktemp -u)
  (while [ ! -e "$stop" ]; do "$a" bench --from "$drain" --open-holes --steps 3000 -t 1 > /dev/null; done) &
  load_pid=$!
  trap 'touch "$stop"; wait $load_pid; rm -f "$stop"' EXIT
fi
declare -A R H
for r in $(seq "$ROUNDS"); do
  for t in "${threads[@]}"; do
    for side in a b; do
      bin=${!side}
      for scene in "${scenes[@]}"; do
        case $scene in
          standard) args=(--from "$slab" --steps 2000) ;;
          drain) args=(--from "$drain" --open-holes --steps 3000) ;;
          lab) args=(--from "$LAB" --lift cylinder --steps 1000) ;;
        esac
        o=$("$bin" bench "${args[@]}" -t "$t")
        R[$side.$scene.$t]+="$(sed -nE 's/^particle_steps_per_second: ([0-9.e+]+)/\1/p' <<< "$o") "
        H[$side.$scene.$t]=$(sed -nE 's/^state hash.*: ([0-9a-f]+)/\1/p' <<< "$o")
      done
    done
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
m() { for v in $1; do awk -v x="$v" 'BEGIN {printf "%.2f ", x / 1e6}'; done; }
echo "Made by \`$([ -n "${SCENES:-}" ] && echo "SCENES=\"$SCENES\" ")$([ -n "$LAB" ] && echo "LAB=$LAB ")$([ "$LOAD" = 1 ] && echo "LOAD=1 ")ROUNDS=$ROUNDS bash bench/two_builds.sh <A>/demcal <B>/demcal $la $lb\` on $(date -u +%Y-%m-%d), $(lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2}'), $(nproc) cores."
echo "A = $la ($("$a" --version)), B = $lb ($("$b" --version))."
echo "Million particle-steps per second, median of $ROUNDS interleaved rounds (in brackets the rounds' values)."
[ "$LOAD" = 1 ] && echo "LOAD=1: every run beside a second one-thread run (A's drainage, over and over, on the other core)."
echo
echo "| scene | threads | A | B | B / A | same bits |"
echo "|---|---|---|---|---|---|"
for scene in "${scenes[@]}"; do
  for t in "${threads[@]}"; do
    ma=$(echo "${R[a.$scene.$t]}" | median) mb=$(echo "${R[b.$scene.$t]}" | median)
    same=no
    [ "${H[a.$scene.$t]}" = "${H[b.$scene.$t]}" ] && same="yes (${H[a.$scene.$t]})"
    case $scene in
      standard) label="standard scene (2000 steps)" ;;
      drain) label="drainage, loose D_t/B = 1 (3000 steps)" ;;
      lab) label="the lab's 100 mm lifting cylinder, its lift (1000 steps)" ;;
    esac
    ra=$(m "${R[a.$scene.$t]}") rb=$(m "${R[b.$scene.$t]}")
    echo "| $label | $t | $(awk -v x="$ma" 'BEGIN {printf "%.2f", x / 1e6}') (${ra% }) | $(awk -v x="$mb" 'BEGIN {printf "%.2f", x / 1e6}') (${rb% }) | $(awk -v x="$ma" -v y="$mb" 'BEGIN {printf "%.3f", y / x}') | $same |"
  done
done
