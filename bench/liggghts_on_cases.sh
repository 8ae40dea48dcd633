#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# LIGGGHTS 3.8 and demcal on the six sinkhole cases' own drainage: each case's packing
# (out/sinkhole/<case>/packing.h5, made by experiments/sinkhole_trapdoor/make_results.sh) is
# written as a LIGGGHTS run by `demcal export --liggghts --open-holes` and stepped by both codes
# from the moment the gate opens, on 1 and 2 cores, one after the other.
# Writes results/bench/liggghts_on_cases.md. From the repository root:
#   bash bench/liggghts_on_cases.sh                 (about 15 minutes on 2 cores)
#   STEPS=2000 CASES="dense_dt1" bash bench/liggghts_on_cases.sh
#
# LIGGGHTS 3.8's mesh walls abort in a periodic slab as thin as the cases' 7.5 mm (every mesh we
# tried, "assertion failed" in region_neighbor_list_I.h), so LIGGGHTS runs each packing copied twice
# across the thickness (a 15 mm period, twice the grains, the same packing and contact density).
# The neighbour skin given to LIGGGHTS is the anchor deck's (0.6 mm); LIGGGHTS starts every contact
# afresh (its data file carries no contact history). Logs stay in out/liggghts_on_cases/.
set -euo pipefail
cd "$(dirname "$0")/.."
DEMCAL=${DEMCAL:-./build/release/demcal}
STEPS=${STEPS:-5000}
CASES=${CASES:-"loose_dt1 dense_dt1 loose_dt2 dense_dt2 loose_dt3 dense_dt3"}
SKIN=${SKIN:-0.0006}
command -v liggghts >/dev/null || { echo "installing liggghts"; apt-get install -y -qq --no-install-recommends liggghts openmpi-bin; }
[ -x "$DEMCAL" ] || bash scripts/setup
work=out/liggghts_on_cases
mkdir -p "$work"

# particle-steps / loop seconds over the "Loop time of T on P procs for N steps with M atoms"
# lines; a chunk's atom count is the mean of its start and end (grains drain out as it runs)
liggghts_rate() {
  awk '/^Loop time of/ {if (seen) {t += $4; ps += $9 * ($12 + prev) / 2} prev = $12; seen = 1}
       END {printf "%.4g %.1f %d\n", ps / t, t, prev}' "$1"
}
# demcal: "grains-left rate" from its bench lines; $4 = extra options (the 2-copy scene)
demcal_rate() {
  "$DEMCAL" bench --from "$1" --open-holes --steps "${3:-$STEPS}" -t "$2" ${4:-} |
    sed -nE 's/^particle_steps_per_second: (.*)/\1/p; s/^scene: .*, ([0-9]+) spheres after the timed steps.*/\1/p' | paste -sd' '
}
m() { awk -v r="$1" 'BEGIN {printf "%.2f", r / 1e6}'; }

rows=()
for c in $CASES; do
  p=out/sinkhole/$c/packing.h5
  [ -f "$p" ] || { echo "$c: no $p (run experiments/sinkhole_trapdoor/make_results.sh $c)"; rows+=("| $c | no packing | | | | | | |"); continue; }
  d=$work/$c
  rm -rf "$d"
  exp=$("$DEMCAL" export "$p" --liggghts "$d" --open-holes --replicate 2 --skin "$SKIN" --steps "$STEPS")
  echo "$c: $exp"
  n=$("$DEMCAL" bench --from "$p" --steps 1 -t 1 | sed -nE 's/^state: .* \(([0-9]+) particles.*/\1/p')
  declare -A L=() D=() R=()
  for np in 1 2; do
    if [ "$np" = 1 ]; then (cd "$d" && liggghts -in in.demcal -log log_np1.lammps > out_np1.txt 2>&1)
    else (cd "$d" && mpirun --allow-run-as-root --oversubscribe -np 2 liggghts -in in.demcal -log log_np2.lammps > out_np2.txt 2>&1); fi
    grep -q "DEMCAL_EXPORT done" "$d/log_np$np.lammps" || { echo "LIGGGHTS failed on $c ($np procs): see $d/out_np$np.txt"; exit 1; }
    set -- $(liggghts_rate "$d/log_np$np.lammps"); L[$np]=$1; L[$np.left]=$3
    set -- $(demcal_rate "$p" "$np"); D[$np]=$2
    set -- $(demcal_rate "$p" "$np" "$STEPS" "--replicate 2 --fresh-contacts"); R[$np]=$2
    echo "  $np core(s): LIGGGHTS $(m "${L[$np]}") M, demcal $(m "${D[$np]}") M (2 copies: $(m "${R[$np]}") M) particle-steps/s"
  done
  ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
  cells="| $c | $n"
  for np in 1 2; do
    cells="$cells | $(m "${L[$np]}") M | $(m "${D[$np]}") M / $(m "${R[$np]}") M | **$(ratio "${D[$np]}" "${L[$np]}")x** / $(ratio "${R[$np]}" "${L[$np]}")x"
  done
  rows+=("$cells |")
done

# The same scene? Grains reach the sink only after about 35 ms, so a longer window on one case
# (2 cores) compares the grains drained through the gate by both codes.
CHECK_CASE=${CHECK_CASE:-loose_dt1}
CHECK_STEPS=${CHECK_STEPS:-20000}
check="(no check run: out/sinkhole/$CHECK_CASE/packing.h5 is missing)"
p=out/sinkhole/$CHECK_CASE/packing.h5
if [ -f "$p" ] && [ "$CHECK_STEPS" -gt 0 ]; then
  d=$work/check_$CHECK_CASE
  rm -rf "$d"
  "$DEMCAL" export "$p" --liggghts "$d" --open-holes --replicate 2 --skin "$SKIN" --steps "$CHECK_STEPS" > /dev/null
  echo "check: $CHECK_CASE, $CHECK_STEPS steps on 2 cores"
  (cd "$d" && mpirun --allow-run-as-root --oversubscribe -np 2 liggghts -in in.demcal -log log_np2.lammps > out_np2.txt 2>&1)
  grep -q "DEMCAL_EXPORT done" "$d/log_np2.lammps" || { echo "LIGGGHTS failed on the check: see $d/out_np2.txt"; exit 1; }
  set -- $(liggghts_rate "$d/log_np2.lammps"); lr=$1; lleft=$3
  atoms=$(sed -nE 's/^([0-9]+) atoms$/\1/p' "$d/data.demcal")
  n=$("$DEMCAL" bench --from "$p" --steps 1 -t 1 | sed -nE 's/^state: .* \(([0-9]+) particles.*/\1/p')
  set -- $(demcal_rate "$p" 2 "$CHECK_STEPS"); dr=$2; dleft=$1
  set -- $(demcal_rate "$p" 2 "$CHECK_STEPS" "--replicate 2 --fresh-contacts"); rr=$2; rleft=$1
  check="Same scene? $CHECK_CASE over $CHECK_STEPS steps ($(awk -v s="$CHECK_STEPS" 'BEGIN {printf "%.1f", s * 2.928e-3}') ms) on 2 cores, grains drained through the gate:"
  check="$check demcal $((n - dleft)) of its $n (the case), demcal $(((atoms - rleft) / 2)) per copy on the 2-copy scene,"
  check="$check LIGGGHTS $(((atoms - lleft) / 2)) per copy (of $((atoms / 2))); rates $(m "$dr") M, $(m "$rr") M and $(m "$lr") M particle-steps/s."
  echo "  $check"
fi

out=results/bench/liggghts_on_cases.md
cpu=$(lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2}')
{
  echo "# LIGGGHTS 3.8 and demcal on the six sinkhole cases' drainage"
  echo
  echo "Made by \`bash bench/liggghts_on_cases.sh\` on $(date -u +%Y-%m-%d), $cpu, $(nproc) cores, demcal $("$DEMCAL" --version),"
  echo "$(grep -h -m1 -o 'LIGGGHTS-PUBLIC [0-9.]*' "$work"/*/log_np1.lammps 2>/dev/null | head -1) (Debian's package)."
  echo
  echo "Each case's packing with its gate opened, $STEPS steps from the opening (the first $(awk -v s="$STEPS" -v dt=2.928e-6 'BEGIN {printf "%.1f", s * dt * 1e3}') ms of drainage), particle-steps per second"
  echo "over the stepping time. demcal: \`demcal bench --from out/sinkhole/<case>/packing.h5 --open-holes --steps $STEPS -t N\`."
  echo "LIGGGHTS: the deck, data file and STL floor written by \`demcal export <packing> --liggghts <dir> --open-holes --replicate 2 --skin $SKIN\`"
  echo "(same contact model, materials, pair parameters, time step, gravity, side walls, floor with the gate open),"
  echo "run with \`liggghts -in in.demcal\` and \`mpirun -np 2 liggghts -in in.demcal\`. demcal is timed on the case itself and on"
  echo "the scene LIGGGHTS runs (\`--replicate 2 --fresh-contacts\`: the same two copies, every contact starting afresh);"
  echo "the ratios are demcal / LIGGGHTS for each."
  echo
  echo "| case | grains | LIGGGHTS 1 core | demcal 1 core: case / 2 copies | ratio | LIGGGHTS 2 cores | demcal 2 cores: case / 2 copies | ratio |"
  echo "|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "$check"
  echo
  echo "Why two copies: LIGGGHTS 3.8 aborts with \"assertion failed (./src/region_neighbor_list_I.h:165)\" when a mesh wall"
  echo "(here the floor with its gate) is used in a periodic slab as thin as the cases' 7.5 mm; the same deck runs with a"
  echo "15 mm period. Each copy is the case's packing, so the grains, their contacts per grain and the floor are the same;"
  echo "a thicker period only lowers LIGGGHTS's share of ghost grains, so the copies, if anything, favour LIGGGHTS."
  echo "LIGGGHTS prints that this contact model is not in its compiled whitelist (\"unoptimized version, increasing"
  echo "runtime by up to 20%\"); the anchor deck (../shared/anchors/liggghts-trapdoor) runs the same model the same way."
} > "$out"
echo "wrote $out"
cat "$out"
