#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Produces results/lifting_cylinder/: the two sweeps of Fig. 4, the default calibration and the
# size-convergence table. About 1 hour on 2 cores. Each step is resumable: re-run the script after a
# kill and finished evaluations are read back from the logs in out/.
#   bash experiments/lifting_cylinder/make_results.sh [step ...]   (steps: sweep_mu_r sweep_mu_s calibrate photo size size_bridge staged lab_size)
set -euo pipefail
cd "$(dirname "$0")/../.."
demcal=${DEMCAL:-$(command -v ./build/release/demcal || command -v demcal || echo ./build/release/demcal)}   # DEMCAL=path runs another build (e.g. a copy, while rebuilding)
res=results/lifting_cylinder
mkdir -p "$res" out
steps=("$@")
[ ${#steps[@]} -gt 0 ] || steps=(sweep_mu_r calibrate sweep_mu_s size)

resume_flag() { [ -e "$1" ] && echo --resume || true; }

keep() {  # copies the small outputs of a run into results/ with the command that made them
  local from=$1 to=$2 cmd=$3
  mkdir -p "$to"
  find "$from" -maxdepth 1 -type f \( -name '*.csv' -o -name '*.png' -o -name '*.pdf' -o -name '*.toml' -o -name '*.log.h5' -o -name '*.txt' \) \
    -exec cp {} "$to"/ \;
  echo "$cmd" > "$to/COMMAND"
}

for step in "${steps[@]}"; do
  case $step in
    sweep_mu_r|sweep_mu_s)
      out=out/$step
      $demcal sweep experiments/lifting_cylinder/$step.toml -o $out $(resume_flag $out/sweep.log.h5) | tee $out.txt
      cp $out.txt $out/terminal.txt
      keep $out $res/$step "demcal sweep experiments/lifting_cylinder/$step.toml -o $out" ;;
    calibrate|photo|size_bridge|staged|lab_size)  # size_bridge: about 1 h alone on 2 cores (30, 45, 60 mm);
      # lab_size: up to about a day (the bridge's seeds until +-0.03, then the 100 mm test itself)
      declare -A config=([calibrate]=calibrate_mu_r [photo]=calibrate_from_photo [size_bridge]=calibrate_size_bridge
                         [staged]=calibrate_staged [lab_size]=calibrate_lab_size)
      name=${config[$step]}
      out=out/$name
      /usr/bin/time -f "wall %e s" $demcal calibrate experiments/lifting_cylinder/$name.toml -o $out \
        $(resume_flag $out/evaluations.csv) 2>&1 | tee $out.txt
      cp $out.txt $out/terminal.txt
      dest=$res/$name; [ "$step" = lab_size ] && dest=$res/lab_size
      keep $out $dest "demcal calibrate experiments/lifting_cylinder/$name.toml -o $out" ;;
    size)
      for d in 20 45; do
        out=out/size_d$d
        $demcal sweep experiments/lifting_cylinder/size_d$d.toml -o $out $(resume_flag $out/sweep.log.h5) | tee $out.txt
        cp $out.txt $out/terminal.txt
        keep $out $res/size_d$d "demcal sweep experiments/lifting_cylinder/size_d$d.toml -o $out"
      done ;;
    *) echo "unknown step $step" >&2; exit 2 ;;
  esac
done
