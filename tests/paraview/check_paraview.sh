#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# ctest paraview.load: ParaView's readers open every step of every XDMF file demcal writes (particles, walls,
# force chains, a sinkhole's displacement and strain grids, a PIV grid), with one time step per
# snapshot and the arrays named. Exits 77 (ctest: skipped) where pvpython (Debian: paraview,
# python3-paraview) is absent.
#   bash tests/paraview/check_paraview.sh DEMCAL_EXE
set -euo pipefail
exe=$1
here=$(cd "$(dirname "$0")" && pwd)
command -v pvpython > /dev/null 2>&1 || { echo "pvpython not found (apt-get install paraview python3-paraview): skipped"; exit 77; }
d=$(mktemp -d /tmp/demcal_paraview.XXXXXX)
trap 'rm -rf "$d"' EXIT
cd "$d"
"$exe" run -o run -t 1 -q > /dev/null
cat > box.toml <<'TOML'
[sinkhole]
width = 0.060
soil_height = 0.030
gate_width = 0.020
periodic_y = true
layer_height = 0.030
friction = 0.4
rolling_friction = 0.3
prep_friction = 0.3
prep_rolling_friction = 0.3
max_drain_time = 0.031
threads = 1
seed = 77
[render]
times = [0.0, 0.01, 0.02]
px_per_m = 5000.0
window = [-0.030, 0.030, 0.0, 0.033]
[output]
directory = "box"
TOML
"$exe" run box.toml -q > /dev/null
cat > piv.toml <<'TOML'
[images]
files = ["box/frames/frame_000.png", "box/frames/frame_001.png", "box/frames/frame_002.png"]
frame_rate = 100.0
[scale]
m_per_px = 2e-4
origin = [150.0, 165.0]
[roi]
rect = [22, 30, 278, 144]
[piv]
subset = 41
step = 10
seed = [40.0, 90.0]
[output]
directory = "piv"
TOML
"$exe" piv piv.toml > /dev/null
snapshots=$(grep -c "<Time" run/snapshots.xdmf)
# the default trapdoor's domain across its periodic slab (run/config.toml's first [domain])
y=$(awk '/^\[domain\]/ {d = 1} d && /^lo/ {gsub(/[][,]/, " "); lo = $4} d && /^hi/ {gsub(/[][,]/, " "); print lo, $4; exit}' run/config.toml)
OMPI_MCA_plm=isolated pvpython --force-offscreen-rendering "$here/check_paraview.py" "$d" "$snapshots" $y
