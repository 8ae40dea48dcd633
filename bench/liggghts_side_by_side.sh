#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Side-by-side throughput of LIGGGHTS 3.8 (Debian's package) and demcal on the same scene: the
# anchor deck ../shared/anchors/liggghts-trapdoor/in.trapdoor (quasi-2D trapdoor, D_t = 50 mm)
# and its demcal twin experiments/bench/trapdoor_anchor.toml, on 1 and 2 cores, one after the
# other on an otherwise idle machine. Writes results/bench/liggghts_side_by_side.md.
#
#   bash bench/liggghts_side_by_side.sh            (about 10 minutes on 2 cores)
#   REUSE=1 bash bench/liggghts_side_by_side.sh    (re-make the report from the logs of the last run)
#   REUSE=liggghts bash bench/liggghts_side_by_side.sh  (re-run demcal only; LIGGGHTS from its last logs,
#                                                       whose date the report gives)
#
# Logs and outputs stay in out/liggghts_side_by_side/ (git-ignored).
# LIGGGHTS is run, not copied: the deck is read from ../shared at run time.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
deck_dir=${DECK_DIR:-$root/../shared/anchors/liggghts-trapdoor}
[ -f "$deck_dir/in.trapdoor" ] || { echo "no LIGGGHTS deck at $deck_dir (set DECK_DIR)"; exit 1; }
command -v liggghts >/dev/null || { echo "installing liggghts"; apt-get install -y -qq --no-install-recommends liggghts openmpi-bin; }
[ -x build/release/demcal ] || bash scripts/setup
work=$root/out/liggghts_side_by_side
mkdir -p "$work"
cp "$deck_dir/in.trapdoor" "$work/"
(cd "$work" &&
 python3 "$deck_dir/make_stl.py" plate floorL.stl -0.1505 -0.025 -0.0005 0.008 0.0 13 1 &&
 python3 "$deck_dir/make_stl.py" plate floorR.stl 0.025 0.1505 -0.0005 0.008 0.0 13 1 &&
 python3 "$deck_dir/make_stl.py" plate gate.stl -0.025 0.025 -0.0005 0.008 0.0 5 1) > /dev/null

# LIGGGHTS: particle-steps per second = sum(M N) / sum(loop) over the "Loop time of X on P procs
# for N steps with M atoms" lines (the deck's own measure).
liggghts_rate() {
  awk '/^Loop time of/ {t += $4; ps += $9 * $12} END {printf "%.4g %.4g %.1f\n", ps / t, ps, t}' "$1"
}
declare -A L D
for np in 1 2; do
  echo "LIGGGHTS on $np process(es)..."
  if [ "${REUSE:-0}" != 0 ] && [ -f "$work/log_np$np.lammps" ]; then :
  elif [ "$np" = 1 ]; then (cd "$work" && liggghts -in in.trapdoor -log log_np1.lammps > out_np1.txt 2>&1)
  else (cd "$work" && mpirun --allow-run-as-root --oversubscribe -np 2 liggghts -in in.trapdoor -log log_np2.lammps > out_np2.txt 2>&1); fi
  L[$np]=$(liggghts_rate "$work/log_np$np.lammps")
  L[$np.date]=$(date -u -r "$work/log_np$np.lammps" "+%Y-%m-%d %H:%M UTC")
  L[$np.gate]=$(grep "^ANCHOR gate done" "$work/log_np$np.lammps" | head -1)
  L[$np.atoms]=$(grep "^ANCHOR gate open" "$work/log_np$np.lammps" | awk '{for (i = 1; i <= NF; ++i) if ($i == "atoms") print $(i + 1)}')
  echo "  ${L[$np]}"
done
for t in 1 2; do
  echo "demcal on $t thread(s)..."
  if [ "${REUSE:-0}" != 1 ] || [ ! -f "$work/demcal_t$t.txt" ]; then
    ./build/release/demcal run experiments/bench/trapdoor_anchor.toml -o "$work/demcal_t$t" -t "$t" -q > "$work/demcal_t$t.txt"
  fi
  D[$t]=$(sed -nE 's/.*particle_steps: ([0-9.e+]+), particle_steps_per_second: ([0-9.e+]+).*/\2 \1/p' "$work/demcal_t$t.txt")
  D[$t.secs]=$(sed -nE 's/.*\(stepping ([0-9.]+) s in all\).*/\1/p' "$work/demcal_t$t.txt")
  D[$t.line]=$(grep "particles:" "$work/demcal_t$t.txt")
  D[$t.atoms]=$(awk -F, '$1 == "\"settle again\"" {print $4}' "$work/demcal_t$t/stages.csv")
  echo "  ${D[$t]}"
done

cpu=$(lscpu | awk -F: '/Model name/ {gsub(/^ +/, "", $2); print $2}')
out=results/bench/liggghts_side_by_side.md
mkdir -p results/bench
{
  echo "# LIGGGHTS 3.8 and demcal side by side: the trapdoor anchor scene"
  echo
  echo "Made by \`bash bench/liggghts_side_by_side.sh\` on $(date -u +%Y-%m-%d), $cpu, $(nproc) cores, demcal $(./build/release/demcal --version)."
  echo "Scene: \`../shared/anchors/liggghts-trapdoor/in.trapdoor\` (LIGGGHTS) and \`experiments/bench/trapdoor_anchor.toml\` (demcal):"
  echo "fill, settle, strike off at 50 mm, settle, open the 50 mm gate, drain; same contact model, parameters and time step."
  echo "Rates are particle-steps per second over the stepping time (LIGGGHTS: its Loop time lines; demcal: its step loop)."
  echo
  echo "| code | cores | particle-steps/s | particle-steps | stepping s | particles in the layer |"
  echo "|---|---|---|---|---|---|"
  for np in 1 2; do set -- ${L[$np]}; echo "| LIGGGHTS 3.8 (run ${L[$np.date]}) | $np | $(printf %.3g "$1") | $2 | $3 | ${L[$np.atoms]} |"; done
  for t in 1 2; do set -- ${D[$t]}; echo "| demcal | $t | $(printf %.3g "$1") | $2 | ${D[$t.secs]} | ${D[$t.atoms]} |"; done
  echo
  echo "Ratio demcal / LIGGGHTS: 1 core $(awk -v a="${D[1]%% *}" -v b="${L[1]%% *}" 'BEGIN {printf "%.2f", a / b}'),"\
       "2 cores $(awk -v a="${D[2]%% *}" -v b="${L[2]%% *}" 'BEGIN {printf "%.2f", a / b}')."
  echo
  echo "LIGGGHTS end of run: ${L[1.gate]}"
  echo
  echo "demcal end of run (1 thread): ${D[1.line]}"
  echo
  echo "The two fills are statistically alike, not identical (different random generators), and demcal drains for a fixed"
  echo "0.08 s while the deck stops when the surface above the gate has dropped 10 mm; the rates, not the totals, compare."
} > "$out"
echo "wrote $out"
cat "$out"
