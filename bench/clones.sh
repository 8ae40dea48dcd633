#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Per-clone throughput against LIGGGHTS 3.8 (issue 29 item 2), on one of two scenes:
#   SCENE=standard (default)  the 20,000-sphere quasi-2D slab of `demcal bench`, settled once
#                             (cached), timed from rest; writes results/bench/clones.md
#   SCENE=drainage            the loose D_t/B = 1 sinkhole case's kept packing with its gate
#                             opened (out/sinkhole/loose_dt1/packing.h5, made by `demcal run
#                             experiments/sinkhole_trapdoor/loose_dt1.toml --packing-only` if
#                             absent), timed from the opening; writes results/bench/clones_drainage.md
#   SCENE=lift                the main job's 30 mm lifting-cylinder test: its packing (seed 1, made
#                             once by a one-point sweep of calibrate_mu_r.toml's [test]) with the
#                             cylinder lifted at 8 mm/s from it (`--lift cylinder`); LIGGGHTS lifts a
#                             128-facet mesh of the cylinder (fix move/mesh), its only way to move
#                             one; writes results/bench/clones_lift.md
# ROUNDS rounds (3), each running, one after the other on 1 and 2 cores, LIGGGHTS on the scene and
# demcal with every kernel clone this CPU runs (DEMCAL_ISA). Medians over the rounds; the
# interleaving puts a slow spell of this VM on every code alike.
#
# LIGGGHTS runs the scene as `demcal export` writes it (deck, data file, walls; the same contact
# model, parameters and time step, the neighbour skin SKIN), every contact starting afresh (its data
# file carries no contact history); demcal is timed on the scene as it is and on LIGGGHTS's
# (`--fresh-contacts --skin SKIN`, SKIN = 0: the state's own skin in both codes;
# the drainage in two copies along the slab, `--replicate 2`, as LIGGGHTS 3.8 cannot run a mesh
# wall in a period as thin as the case's 7.5 mm: results/bench/liggghts_on_cases.md). The ratios
# are demcal on LIGGGHTS's scene / LIGGGHTS, per particle-step, set against issue 29's goals (at
# least 4x per core and 3x on 2 cores).
#
#   bash bench/clones.sh                  (about 6 minutes on 2 cores)
#   SCENE=drainage bash bench/clones.sh   (about 5 minutes)
#   SCENE=lift bash bench/clones.sh       (about 5 minutes, and 2 the first time for the packing)
#   ROUNDS=5 STEPS=3000 bash bench/clones.sh
set -euo pipefail
cd "$(dirname "$0")/.."
DEMCAL=${DEMCAL:-./build/release/demcal}
ROUNDS=${ROUNDS:-3}
STEPS=${STEPS:-2000}
N=${N:-20000}
SKIN=${SKIN:-0.0006}
command -v liggghts > /dev/null || { echo "installing liggghts"; apt-get install -y -qq --no-install-recommends liggghts openmpi-bin; }
[ -x "$DEMCAL" ] || bash scripts/setup
SCENE=${SCENE:-standard}
work=out/bench_clones
mkdir -p "$work"

case $SCENE in
  standard)
    # the settled slab (made once, then reused by every run)
    "$DEMCAL" bench --particles "$N" --steps 1 -t 2 --cache "$work/cache" > "$work/settle.txt"
    packing=$(ls "$work"/cache/standard_slab_n"$N"_*.h5 | head -1)
    as_is=() fresh=() export_flags=()
    out=results/bench/clones.md
    title="the standard scene"
    scene="\`demcal bench --particles $N\`'s settled quasi-2D slab ($packing), $STEPS steps from rest"
    ;;
  drainage)
    packing=out/sinkhole/loose_dt1/packing.h5
    [ -f "$packing" ] || "$DEMCAL" run experiments/sinkhole_trapdoor/loose_dt1.toml --packing-only -q > /dev/null
    as_is=(--open-holes) fresh=(--open-holes --replicate 2) export_flags=(--open-holes --replicate 2)
    out=results/bench/clones_drainage.md
    title="a sinkhole drainage"
    scene="the loose D_t/B = 1 case's packing ($packing) with its gate opened, $STEPS steps from the opening; LIGGGHTS and demcal's 'fresh contacts' rows on two copies of it along the slab"
    ;;
  lift)
    made=out/bench_lift
    packing=$(ls "$made"/out/packings/packing_seed1_*.h5 2> /dev/null | head -1 || true)
    if [ -z "$packing" ]; then
      mkdir -p "$made"
      sed -n '/^\[test\]/,/^\[evaluation\]/p' experiments/lifting_cylinder/calibrate_mu_r.toml | sed '$d' > "$made/study.toml"
      printf '[evaluation]\nseeds = [1]\nestimator = "silhouette"\nthreads_per_run = 2\nparallel_runs = 1\n[sweep]\n[[sweep.axis]]\nparameter = "rolling_friction"\nvalues = [0.2]\n' >> "$made/study.toml"
      "$DEMCAL" sweep "$made/study.toml" -o "$made/out" -q > "$made/sweep.txt"
      packing=$(ls "$made"/out/packings/packing_seed1_*.h5 | head -1)
    fi
    SKIN=0  # the packing's own skin
    as_is=(--lift cylinder) fresh=(--lift cylinder) export_flags=(--lift cylinder)
    out=results/bench/clones_lift.md
    title="the 30 mm lifting cylinder's lift"
    scene="the main job's 30 mm lifting-cylinder packing ($packing: fill and settle of seed 1) with the cylinder lifted at 8 mm/s from it (\`--lift cylinder\`), $STEPS steps; LIGGGHTS lifts a 128-facet mesh of the cylinder (fix move/mesh), its only way to move one"
    ;;
  *) echo "SCENE must be standard, drainage or lift, not '$SCENE'" >&2; exit 2 ;;
esac
echo "scene: $packing"
# demcal on LIGGGHTS's scene is given LIGGGHTS's skin as well
skin_flag=()
awk -v s="$SKIN" 'BEGIN {exit !(s > 0)}' && skin_flag=(--skin "$SKIN")
lig=$work/liggghts_$SCENE
rm -rf "$lig"
"$DEMCAL" export "$packing" --liggghts "$lig" --skin "$SKIN" --steps "$STEPS" "${export_flags[@]}" > /dev/null

isas=()
for isa in x86-64 x86-64-v3 x86-64-v4; do
  DEMCAL_ISA=$isa "$DEMCAL" --version > /dev/null 2>&1 && isas+=("$isa")
done

# LIGGGHTS: particle-steps per second over its Loop time lines
liggghts_rate() { awk '/^Loop time of/ {t += $4; ps += $9 * $12} END {printf "%.6g\n", ps / t}' "$1"; }
demcal_rate() { sed -nE 's/^particle_steps_per_second: ([0-9.e+]+)/\1/p' "$1"; }

declare -A R  # R[code|cores] = "rate rate rate ..."
for r in $(seq 1 "$ROUNDS"); do
  for np in 1 2; do
    echo "round $r, $np core(s)"
    log=$work/lig_${SCENE}_r${r}_np$np.lammps
    if [ "$np" = 1 ]; then
      (cd "$lig" && liggghts -in in.demcal -log "../$(basename "$log")" > /dev/null 2>&1)
    else
      (cd "$lig" && mpirun --allow-run-as-root --oversubscribe -np 2 liggghts -in in.demcal -log "../$(basename "$log")" \
        > /dev/null 2>&1)
    fi
    grep -q "DEMCAL_EXPORT done" "$log" || { echo "LIGGGHTS failed: see $log"; exit 1; }
    R["LIGGGHTS 3.8|$np"]+="$(liggghts_rate "$log") "
    for isa in "${isas[@]}"; do
      t=$work/demcal_${SCENE}_${isa}_r${r}_np$np
      DEMCAL_ISA=$isa "$DEMCAL" bench --from "$packing" --steps "$STEPS" -t "$np" "${as_is[@]}" > "$t.txt"
      DEMCAL_ISA=$isa "$DEMCAL" bench --from "$packing" --steps "$STEPS" -t "$np" "${fresh[@]}" "${skin_flag[@]}" --fresh-contacts \
        > "${t}_fresh.txt"
      R["demcal $isa|$np"]+="$(demcal_rate "$t.txt") "
      R["demcal $isa, fresh contacts|$np"]+="$(demcal_rate "${t}_fresh.txt") "
    done
  done
done

skin_text() { if [ ${#skin_flag[@]} -gt 0 ]; then echo "$SKIN m"; else echo "the state's own"; fi; }
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : 0.5 * (v[NR / 2] + v[NR / 2 + 1])}'; }
m() { awk -v x="$1" 'BEGIN {printf "%.2f", x / 1e6}'; }
cpu=$(lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2}')
{
  echo "# Kernel clones against LIGGGHTS 3.8: $title"
  echo
  echo "Made by \`SCENE=$SCENE bash bench/clones.sh\` (ROUNDS=$ROUNDS, STEPS=$STEPS) on $(date -u +%Y-%m-%d), $cpu, $(nproc) cores,"
  echo "demcal $("$DEMCAL" --version | sed 's/ (kernels.*//'); LIGGGHTS $(grep -h -m1 -o 'LIGGGHTS-PUBLIC [0-9.]*' "$work"/lig_${SCENE}_r1_np1.lammps | head -1) (Debian)."
  echo "Scene: $scene."
  echo "Million particle-steps per second, median of $ROUNDS interleaved rounds (each round: LIGGGHTS, then every clone);"
  echo "in brackets the rounds' values. Ratio: demcal on LIGGGHTS's scene (its skin, $(skin_text), every contact fresh as LIGGGHTS starts) / LIGGGHTS (per particle-step)."
  echo
  echo "| code | 1 core | 2 cores | ratio 1 core | ratio 2 cores |"
  echo "|---|---|---|---|---|"
  l1=$(echo "${R["LIGGGHTS 3.8|1"]}" | median)
  l2=$(echo "${R["LIGGGHTS 3.8|2"]}" | median)
  for code in LIGGGHTS $(for isa in "${isas[@]}"; do echo "demcal_${isa}_as demcal_${isa}_fresh"; done); do
    case $code in
      demcal_*_as) isa=${code#demcal_}; isa=${isa%_as}; key="demcal $isa" ;;
      demcal_*_fresh) isa=${code#demcal_}; isa=${isa%_fresh}; key="demcal $isa, fresh contacts" ;;
      *) key="LIGGGHTS 3.8" ;;
    esac
    a=$(echo "${R["$key|1"]}" | median)
    b=$(echo "${R["$key|2"]}" | median)
    list1=$(for v in ${R["$key|1"]}; do m "$v"; echo -n " "; done)
    list2=$(for v in ${R["$key|2"]}; do m "$v"; echo -n " "; done)
    r1="-" r2="-"
    case $key in *"fresh contacts"*) r1=$(awk -v a="$a" -v l="$l1" 'BEGIN {printf "%.2fx", a / l}'); r2=$(awk -v a="$b" -v l="$l2" 'BEGIN {printf "%.2fx", a / l}') ;; esac
    case $key in LIGGGHTS*) r1="1" r2="1" ;; esac
    echo "| $key | $(m "$a") (${list1% }) | $(m "$b") (${list2% }) | $r1 | $r2 |"
  done
  echo
  echo "Every clone gives the same bits (\`IsaClones.*\`, \`demcal bench\`'s state hash); every clone of the laws is"
  echo "vectorised at its width (\`isa.clone_width\`)."
  echo
  echo "Against issue 29's goals (at least 4x LIGGGHTS per core and 3x on 2 cores, with every clone), the ratio of"
  echo "the medians (the verdict) and each round's own ratio:"
  for isa in "${isas[@]}"; do
    key="demcal $isa, fresh contacts"
    a=$(echo "${R["$key|1"]}" | median)
    b=$(echo "${R["$key|2"]}" | median)
    # each round's own ratio too (demcal and LIGGGHTS minutes apart, a slow spell on both)
    per1=$(paste -d/ <(echo "${R["$key|1"]}" | tr ' ' '\n' | grep -v '^$') \
      <(echo "${R["LIGGGHTS 3.8|1"]}" | tr ' ' '\n' | grep -v '^$') | awk -F/ '{printf "%.2f ", $1 / $2}')
    per2=$(paste -d/ <(echo "${R["$key|2"]}" | tr ' ' '\n' | grep -v '^$') \
      <(echo "${R["LIGGGHTS 3.8|2"]}" | tr ' ' '\n' | grep -v '^$') | awk -F/ '{printf "%.2f ", $1 / $2}')
    awk -v isa="$isa" -v a="$a" -v b="$b" -v l1="$l1" -v l2="$l2" -v p1="${per1% }" -v p2="${per2% }" 'BEGIN {
      r1 = a / l1; r2 = b / l2
      v1 = (r1 >= 4) ? "met" : "not met"; v2 = (r2 >= 3) ? "met" : "not met"
      printf "- %s: %.2fx per core (%s; the rounds: %s), %.2fx on 2 cores (%s; the rounds: %s)\n", isa, r1, v1, p1, r2, v2, p2 }'
  done
} > "$out"
cat "$out"
