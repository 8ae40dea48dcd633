#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Issue 13 item 14: how dense can tapping make the sinkhole box? Void ratio against compaction
# effort (tap intensity Gamma x number of taps), frictionless preparation (the densest settling),
# periodic thickness, D_t = 50 mm (one 50 mm layer, so each tap shakes the whole fill), a box 100 mm
# wide (the core's void ratio is clear of the side walls by 2 d_max and does not depend on the
# width: results/sinkhole_trapdoor/packing_limits.md gives 0.558 for the 300 mm box untapped).
# Two seeds at no taps and at the largest effort give the realisation spread.
# Usage from the repository root (about 30 min on 2 cores; two runs side by side, one thread each):
#   bash experiments/sinkhole_trapdoor/compaction/run.sh > results/sinkhole_trapdoor/compaction.md
set -euo pipefail
DEMCAL=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}
OUT=out/sinkhole/compaction
mkdir -p "$OUT"
configs=()
add() {  # name gamma taps prep_friction seed
  local f="$OUT/$1.toml"
  cat > "$f" <<TOML
# written by experiments/sinkhole_trapdoor/compaction/run.sh
[sinkhole]
width = 0.100
soil_height = 0.050
periodic_y = true
prep_friction = $4
prep_rolling_friction = $4
compaction = "$( [ "$3" = 0 ] && echo none || echo tap )"
tap_intensity = $2
tap_count = $3
tap_frequency = 30.0
tap_rest = 0.03
threads = 1
seed = $5

[output]
directory = "$OUT/$1"
TOML
  configs+=("$1")
}
add mu0_taps0_s1 0 0 0.0 20261220
add mu0_taps0_s2 0 0 0.0 20261221
for g in 1.5 3; do
  for n in 10 30 100; do add "mu0_gamma${g}_taps${n}_s1" "$g" "$n" 0.0 20261220; done
done
add mu0_gamma5_taps30_s1 5 30 0.0 20261220
add mu0_gamma3_taps100_s2 3 100 0.0 20261221
# a rough preparation (the loose cases' knob) tapped: how far tapping alone brings it
add mu0.4_taps0_s1 0 0 0.4 20261220
add mu0.4_gamma3_taps30_s1 3 30 0.4 20261220
# a run is kept when its marker holds the checksum of its config (re-running the script after an
# interruption runs only what is missing or changed)
todo=()
for n in "${configs[@]}"; do
  [ -f "$OUT/$n.done" ] && [ "$(cat "$OUT/$n.done")" = "$(sha1sum < "$OUT/$n.toml")" ] && continue
  todo+=("$n")
done
run_one() {
  "$DEMCAL" run "$OUT/$1.toml" --packing-only -q --force > "$OUT/$1.log" 2>&1 || { echo "failed: $1" >&2; cat "$OUT/$1.log" >&2; return 1; }
  sha1sum < "$OUT/$1.toml" > "$OUT/$1.done"
}
export -f run_one
export DEMCAL OUT
[ ${#todo[@]} -eq 0 ] || printf '%s\n' "${todo[@]}" | xargs -P 2 -I{} bash -c 'run_one {}'

echo "# Tap compaction of the sinkhole box: void ratio against compaction effort"
echo
echo "Made by \`bash experiments/sinkhole_trapdoor/compaction/run.sh\` on $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version | head -1)."
echo "Box 100 x 7.5 mm (periodic thickness), D_t = 50 mm in one layer, spheres 1.8-3.0 mm (S = 3). A tap: one"
echo "cycle of vertical box acceleration Gamma g sin(2 pi 30 Hz t), then 30 ms at rest; after the taps the layer"
echo "settles, is struck off, settles, and re-equilibrates at mu = 0.4, mu_r = 0.3. Core region: clear of the side"
echo "walls, floor and surface by 2 d_max. Target of dense D_t/B = 3 (Table 1): e = 0.53."
echo
echo "| prep friction | Gamma | taps | seed | particles | e core | e whole layer | wall s |"
echo "|---|---|---|---|---|---|---|---|"
for n in "${configs[@]}"; do
  s=$OUT/$n/packing_summary.toml
  get() { grep "^$1 = " "$s" | head -1 | sed 's/^[^=]*= //; s/"//g'; }
  f=$OUT/$n.toml
  cfg() { grep "^$1 = " "$f" | head -1 | sed 's/^[^=]*= //'; }
  taps=$(cfg tap_count); gamma=$( [ "$taps" = 0 ] && echo - || cfg tap_intensity )
  printf '| %s | %s | %s | %s | %s | %.3f | %.3f | %.0f |\n' "$(cfg prep_friction)" "$gamma" "$taps" "$(cfg seed)" \
    "$(get particles)" "$(get void_ratio_core)" "$(get void_ratio_whole_layer)" "$(get packing_wall_s)"
done
