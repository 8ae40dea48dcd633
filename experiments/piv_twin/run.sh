#!/usr/bin/env bash
# The PIV twin experiment: render a DEM run with known mu_r, run demcal's PIV on the frames,
# calibrate mu_r to the PIV fields from another start, and copy what is committed into
# results/piv/twin/. Usage from the repository root: bash experiments/piv_twin/run.sh
set -euo pipefail
DEMCAL=${DEMCAL:-./build/release/demcal}
d=experiments/piv_twin
res=results/piv/twin
rm -rf out/piv_twin
mkdir -p "$res" out/piv_twin
{
  echo "\$ demcal run $d/truth.toml";        /usr/bin/time -f "wall %e s" "$DEMCAL" run $d/truth.toml -q
  echo "\$ demcal piv $d/piv.toml";          /usr/bin/time -f "wall %e s" "$DEMCAL" piv $d/piv.toml
  echo "\$ demcal calibrate $d/calibrate.toml"; /usr/bin/time -f "wall %e s" "$DEMCAL" calibrate $d/calibrate.toml
} 2>&1 | tee out/piv_twin/terminal.txt
cp out/piv_twin/terminal.txt out/piv_twin/calibrate/{result.toml,evaluations.csv,misfit.png,misfit_vs_rolling_friction.png} "$res/"
cp out/piv_twin/truth/frames/frame_002.png "$res/rendered_frame_20ms.png"
ls out/piv_twin/piv/*.png | tail -1 | xargs -I{} cp {} "$res/piv_last_frame.png" || true
echo "bash experiments/piv_twin/run.sh   # $(date -u +%F), $(nproc) cores, $("$DEMCAL" --version)" > "$res/COMMAND"
