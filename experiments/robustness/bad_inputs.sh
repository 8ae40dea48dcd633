#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Issue 13's reproductions, tried as a new user would: bad inputs, a full disk, a kill, real image
# sequences. Each row is one command with its exit status, the message demcal printed and what
# was kept on disk. Writes results/robustness/bad_inputs.md (about 4 minutes on 2 cores).
#   bash experiments/robustness/bad_inputs.sh [DEMCAL_BINARY]
# The CI tests that pin each behaviour are named in results/robustness/README.md.
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
D=$(realpath "${1:-${DEMCAL:-$(command -v "$root/build/release/demcal" || command -v demcal)}}")
PY=/usr/bin/python3
work=$root/out/robustness
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
table=$work/rows.md
: > "$table"
data=$root/../shared/data/piv/dice_integer_shift

# One row: item, what was tried, the command (run by bash -c), then a check that prints what was kept.
row() {
  local item=$1 label=$2 cmd=$3 check=${4:-}
  local out rc msg kept=""
  out=$(bash -c "$cmd" 2>&1)
  rc=$?
  msg=$(printf '%s\n' "$out" | grep -E 'demcal: |error|Error|refus|cannot|not written|made again|FAILED|interrupted' | tail -n 2 |
    sed -E -e "s|$work/||g" -e "s|$root/||g" -e 's/x{12,}\/y{12,}/x...x\/y...y/g' | tr '\n' ' ' | cut -c1-260)
  [ -n "$check" ] && kept=$(bash -c "$check" 2>&1 | tr '\n' ' ' | cut -c1-200)
  printf '| %s | %s | %s | %s | %s |\n' "$item" "$label" "$rc" "${msg//|/\\|}" "${kept//|/\\|}" >> "$table"
  printf '%-4s %-44s exit %s\n' "$item" "$label" "$rc"
}

# ---- inputs ----
cat > tiny.toml <<'EOF'
[test]
diameter = 0.020
fill_height = 0.015
lift_speed = 0.05
prep_friction = 0.4
prep_rolling_friction = 0.3
[evaluation]
seeds = [1]
[sweep]
[[sweep.axis]]
parameter = "rolling_friction"
values = [0.1, 0.3]
EOF
sed 's/^\[evaluation\]/fill_solid_fraction = 0.05\n[evaluation]/' tiny.toml > allfail.toml
scene=$root/tests/fixtures/tiny_trapdoor.toml
cp "$scene" scene.toml
sub() { sed "s|$2|$3|" "$1"; }   # file, from, to
sub scene.toml 'duration = 0.05' 'duration = inf' > s_dur.toml
sub scene.toml 'max_time = 0.05' 'max_time = inf' > s_maxt.toml
sub scene.toml 'snapshot_interval = 0.01' 'snapshot_interval = inf' > s_snap.toml
sub scene.toml 'gravity = \[0.0, 0.0, -9.81\]' 'gravity = [0.0, nan, -9.81]' > s_grav.toml
sub scene.toml 'center = \[0.0, 0.00375, 0.0\]' 'center = [nan, 0.00375, 0.0]' > s_wall.toml
sub scene.toml 'velocity = \[0.0, 0.0, -0.1\]' 'velocity = [0.0, 0.0, inf]' > s_vel.toml
sub scene.toml 'hi = \[0.051, 0.0085, 0.100\]' 'hi = [0.051, 0.0085, 0.100]\nperiodic = [1, 0, 0]' > s_per.toml
sub scene.toml 'solid_volume = 2.0e-6' 'solid_volume = 1e6' > s_vol.toml
sub tiny.toml 'lift_speed = 0.05' 'lift_speed = inf' > t_lift.toml
sub tiny.toml 'lift_speed = 0.05' 'lift_speed = 0.05\nmax_settle_time = inf' > t_settle.toml
sub tiny.toml 'diameter = 0.020' 'diameter = 50.0' > t_big.toml
sub tiny.toml 'seeds = \[1\]' 'seeds = [1e30]' > t_seed.toml
sub tiny.toml 'seeds = \[1\]' 'seeds = "1"' > t_seedstr.toml
$PY - "$root/experiments/piv_twin/calibrate.toml" <<'EOF'
import re, sys
t = open(sys.argv[1]).read()
for name, value in (("c_num.toml", "measured = 5"), ("c_str.toml", 'measured = "a.csv"')):
    open(name, "w").write(re.sub(r"measured = \[[^\]]*\]", value, t, count=1, flags=re.S))
EOF
printf '[test]\ndiameter = 0.020\nfill_height = 0.015\nlift_speed = 0.05\n[evaluation]\nseeds = [1]\n[calibration]\nalgorithm = "newton"\ntarget_aor = 26\n[[parameter]]\nname = "rolling_friction"\nlo = 0\nhi = 1\n' > c_alg.toml
sed 's/"newton"/"secant"\nmax_evaluations = 1\nfinal_seeds = 1/' c_alg.toml > c_alg_fixed.toml
python_big_png() {  # a 30000 x 30000 grey PNG of zeros (about 1 MB compressed)
  $PY - "$1" <<'EOF'
import struct, sys, zlib
w = h = 30000
def chunk(t, d): return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
z = zlib.compressobj(9); row = b"\0" * (w + 1); idat = b"".join(z.compress(row) for _ in range(h)) + z.flush()
open(sys.argv[1], "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) + chunk(b"IDAT", idat) + chunk(b"IEND", b""))
EOF
}
piv_cfg() {  # name, image list (ref first), seed, extra [piv] lines
  local files=""
  for f in $2; do files="$files\"$f\", "; done
  printf '[images]\nfiles = [%s]\n[scale]\nm_per_px = 1e-4\n[roi]\nrect = [15, 15, 481, 481]\n[piv]\nsubset = 31\nstep = 16\nsearch_radius = 16\nseed = %s\n%s\n[output]\ndirectory = "%s"\npng_every = 0\n' \
    "${files%, }" "$3" "${4:-}" "out_$1" > "$1.toml"
}
if [ -d "$data" ]; then
  piv_cfg seq15 "$data/ref.tif $data/def_1.tif $data/def_2.tif $data/def_5.tif $data/def_10.tif $data/def_15.tif" "[256, 256]"
  piv_cfg seq10 "$data/ref.tif $data/def_10.tif $data/def_10.tif" "[256, 256]"
  piv_cfg seedout "$data/ref.tif $data/def_1.tif" "[900, 256]"
  piv_cfg noconv "$data/ref.tif $data/def_1.tif" "[256, 256]" "max_iterations = 1"
  sed -i 's/search_radius = 16/search_radius = 0/' noconv.toml
fi
python_big_png big.png
printf '[images]\nfiles = ["big.png", "big.png"]\n[scale]\nm_per_px = 1e-4\n[piv]\nsubset = 31\nstep = 16\n[output]\ndirectory = "out_big"\n' > big.toml
ln -sf /dev/zero zero.toml
ln -sf loop_a loop_b && ln -sf loop_b loop_a
echo "a file" > a_file
long=$(printf 'x%.0s' $(seq 1 300))/$(printf 'y%.0s' $(seq 1 300))

evals() { $PY -c "import sys; sys.path.insert(0, '$root/build/release/python'); import demcal; print(len(demcal.read_evaluation_log('$1')['evaluations']), 'evaluations in', '$1'.split('/')[-1])"; }
same() { for f in "$@"; do cmp -s "$f" "keep/$(basename "$f")" && echo "$(basename "$f") unchanged" || echo "$(basename "$f") CHANGED"; done; }
export -f evals same
export PY root

# ---- data loss (items 1-6) ----
row 1 "full disk (ulimit -f 12) during a sweep" "trap '' XFSZ; ulimit -f 12; $D sweep tiny.toml -o full -q" "evals full/sweep.log.h5"
row 1 "--resume after the full disk" "$D sweep tiny.toml -o full -q --resume" "evals full/sweep.log.h5; ls full | tr '\n' ' '"
mkdir -p keep && cp full/sweep.csv full/sweep.png full/sweep.pdf keep/
row 1 "finished sweep re-drawn under a 1 KiB limit" "trap '' XFSZ; ulimit -f 1; $D sweep tiny.toml -o full -q --resume" "same full/sweep.csv full/sweep.png full/sweep.pdf; ls full | grep -c tmp"
$D run scene.toml -o run_a -t 1 -q > /dev/null 2>&1
row 1 "a scene run under a 64 KiB limit" "trap '' XFSZ; ulimit -f 64; $D run scene.toml -o run_full -t 1 -q" "ls run_full | tr '\n' ' '"
row 2 "5,000 log appends (results/bench/evaluation_log.md)" "true" "grep -E 'NthAppend/(50|5000)/' $root/results/bench/evaluation_log.md | awk '{print \$1, \$2, \$3}'"
$D sweep tiny.toml -o ok -q > /dev/null 2>&1
mkdir -p dmg/packings && cp ok/packings/*.h5 dmg/packings/ && for f in dmg/packings/*.h5; do truncate -s 50% "$f"; done
row 3 "a packing cut in half, then a sweep" "$D sweep tiny.toml -o dmg -q" "evals dmg/sweep.log.h5"
row 4 "run killed at its 2nd checkpoint rename" "DEMCAL_FAULT_KILL_AT_COMMIT=2 $D run scene.toml -o run_k -t 1 -q" "ls run_k | tr '\n' ' '"
row 4 "... then --resume" "$D run scene.toml -o run_k -t 1 -q --resume" \
  "cmp -s run_a/series.csv run_k/series.csv && echo series.csv identical; cut -d, -f1-5 run_a/stages.csv > a.s; cut -d, -f1-5 run_k/stages.csv > k.s; cmp -s a.s k.s && echo stages.csv identical; ls run_k | grep -c tmp"
row 5 "a second run into a finished run's folder" "$D run scene.toml -o run_a -t 1 -q" "cmp -s run_a/series.csv run_k/series.csv && echo the first run kept"
row 5 "the same with --force" "$D run scene.toml -o run_a -t 1 -q --force" ""

# ---- crashes and silent acceptance (items 7-11) ----
row 7 "output path is a file" "$D run scene.toml -o a_file -q"
row 7 "output path under /proc (not writable)" "$D run scene.toml -o /proc/demcal_out -q"
row 7 "output path of 601 characters" "$D run scene.toml -o $long -q"
row 7 "output path is a symlink loop" "$D sweep tiny.toml -o loop_a -q"
row 7 "huge solid_volume" "$D run s_vol.toml -o o_vol -q"
row 7 "sweep of 8e9 points" "$PY -c \"print(open('tiny.toml').read().replace('values = [0.1, 0.3]', ''.join(['values = [' + ', '.join(str(0.1 + 1e-4 * k) for k in range(2000)) + ']\\n[[sweep.axis]]\\nparameter = \\\"%s\\\"\\n' % p for p in ('friction', 'restitution')]) + 'values = [' + ', '.join(str(0.1 + 1e-4 * k) for k in range(2000)) + ']'))\" > huge.toml; $D sweep huge.toml -o o_huge -q"
row 7 "config is a link to /dev/zero" "$D run zero.toml -q"
row 7 "a 30000 x 30000 PNG" "$D piv big.toml"
row 8 "[calibrate] measured = 5" "$D calibrate c_num.toml -o o_cnum"
row 8 "[calibrate] measured = \"a.csv\"" "$D calibrate c_str.toml -o o_cstr"
row 8 "aor --axis nan nan nan" "$D aor run_a/checkpoint.h5 --axis nan nan nan"
cp run_a/checkpoint.h5 flip.h5
row 8 "40 random single-bit flips of a checkpoint" "n=0; for k in \$(seq 1 40); do cp run_a/checkpoint.h5 flip.h5; $PY -c \"import os, random; random.seed(\$k); p = 'flip.h5'; b = bytearray(open(p, 'rb').read()); i = random.randrange(len(b)); b[i] ^= 1 << random.randrange(8); open(p, 'wb').write(b)\"; $D aor flip.h5 > flip.txt 2>&1; r=\$?; [ \$r -eq 2 ] && n=\$((n + 1)); done; echo \"demcal: \$n of 40 refused with status 2 (\$(grep -o 'damaged[^)]*)' flip.txt | head -1))\"; exit 0"
row 9 "stage duration = inf" "$D run s_dur.toml -o o_dur -q"
row 9 "settle max_time = inf" "$D run s_maxt.toml -o o_maxt -q"
row 9 "snapshot_interval = inf" "$D run s_snap.toml -o o_snap -q"
row 9 "gravity = [0, nan, -9.81]" "$D run s_grav.toml -o o_grav -q"
row 9 "a NaN wall point" "$D run s_wall.toml -o o_wall -q"
row 9 "insertion velocity inf" "$D run s_vel.toml -o o_vel -q"
row 9 "lift_speed = inf" "$D sweep t_lift.toml -o o_lift -q"
row 9 "max_settle_time = inf" "$D sweep t_settle.toml -o o_settle -q"
row 10 "cylinder diameter = 50 m" "$D sweep t_big.toml -o o_big -q"
row 10 "seed = 1e30" "$D sweep t_seed.toml -o o_seed -q"
row 10 "a sweep whose every point fails" "$D sweep allfail.toml -o o_allfail -q" "evals o_allfail/sweep.log.h5"
row 11 "seeds = \"1\"" "$D sweep t_seedstr.toml -o o_seedstr -q"
row 11 "periodic = [1, 0, 0]" "$D run s_per.toml -o o_per -q"
row 11 "unknown algorithm (newton)" "$D calibrate c_alg.toml -o o_alg" "ls o_alg 2>/dev/null | tr '\n' ' '"
row 11 "... the corrected file into the same folder" "$D calibrate c_alg_fixed.toml -o o_alg -q" "ls o_alg | tr '\n' ' '"
row 11 "SIGINT 0.3 s into a run" "timeout --preserve-status -s INT 0.3 $D run scene.toml -o o_int -t 1" "ls o_int | tr '\n' ' '"
# issue 30 items 17 and 19: an output error without a crash; work that would hang or flood
sub scene.toml 'rayleigh_fraction = 0.2 ' 'rayleigh_fraction = 1e-6 ' > s_ray.toml
sub scene.toml 'rest_velocity = 2e-4' 'rest_velocity = 0' > s_rest0.toml
sub scene.toml 'snapshot_interval = 0.01' 'snapshot_interval = 1e-12' > s_snap12.toml
row 30.19 "rayleigh_fraction = 1e-6" "$D run s_ray.toml -o o_ray -q"
row 30.19 "settle rest_velocity = 0" "$D run s_rest0.toml -o o_rest0 -q"
row 30.19 "snapshot_interval = 1e-12" "$D run s_snap12.toml -o o_snap12 -q" "ls o_snap12 2>/dev/null | wc -l"
sub scene.toml 'max_time = 0.05' 'max_time = 1e4' | sed 's/snapshot_interval = 0.01/snapshot_interval = 1/' > s_settle1e4.toml
row 30.19 "a settle of max_time = 1e4 s" "$D run s_settle1e4.toml -o o_settle1e4 -q" "ls o_settle1e4 2>/dev/null | wc -l"
{ cat scene.toml; printf '[[wall]]\nname = "second floor"\ntype = "plane"\nmaterial = "acrylic"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n'; } > s_coincide.toml
row 30.20 "a plane on the floor plate" "$D run s_coincide.toml -o o_coincide -q"
{ cat scene.toml; printf '[[wall]]\nname = "lid"\ntype = "plane"\nmaterial = "acrylic"\npoint = [0.0, 0.0, 0.095]\nnormal = [0.0, 0.0, 1.0]\n'; } > s_inside.toml
row 30.21 "every sphere behind a plane" "$D run s_inside.toml -o o_inside -q"
if [ -d "$data" ]; then
  row 11 "PIV seed outside the image" "$D piv seedout.toml"
  row 12 "PIV from one seed: ref, 1, 2, 5, 10, 15 px" "$D piv seq15.toml" "tail -n +3 out_seq15/frame_0005.csv | awk -F, '{e = \$5 - 15; if (e < 0) e = -e; if (e > m + 0) m = e; n++} END {printf \"%d subsets at 15 px, max abs(u - 15) = %g px\\n\", n, m}'"
  row 12 "PIV from one seed: ref, 10, 10 px" "$D piv seq10.toml" "tail -n +3 out_seq10/frame_0002.csv | awk -F, '{e = \$5 - 10; if (e < 0) e = -e; if (e > m + 0) m = e; n++} END {printf \"%d subsets at 10 px, max abs(u - 10) = %g px\\n\", n, m}'"
  row 13 "PIV seed that IC-GN cannot converge (1 iteration)" "$D piv noconv.toml"
  printf '[images]\nfiles = ["%s/ref.tif", "%s/def_1.tif"]\n[piv]\nsubset = 31\nstep = 20\n' "$data" "$data" > fsize.toml
  row 30.17 "PIV under a 8 KiB file-size limit" "trap '' XFSZ; ulimit -f 8; $D piv fsize.toml -o o_fsize"
fi

ver=$($D --version | head -1)
mkdir -p "$root/results/robustness"
{
  echo "# Bad inputs, a full disk, a kill: what demcal does"
  echo
  echo "Made by \`bash experiments/robustness/bad_inputs.sh\` on $(date -u +%Y-%m-%d), demcal $ver."
  echo "One row per command (issue 13's reproductions; the item numbers are the issue's). Exit status: 0 done,"
  echo "2 bad input, 3 a run or write error; 137 and 130 only where the row itself kills (SIGKILL at a"
  echo "checkpoint's rename) or interrupts (SIGINT) the run. \"Kept\" is what was on disk afterwards."
  echo
  echo "| item | input tried | exit | message | kept |"
  echo "|---|---|---|---|---|"
  cat "$table"
} > "$root/results/robustness/bad_inputs.md"
echo "wrote results/robustness/bad_inputs.md"
