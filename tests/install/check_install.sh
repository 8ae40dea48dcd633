#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# ctest install.prefix: `cmake --install` of a build into a temporary prefix, then the installed
# binary and Python module run from there (nothing read from the build or source tree).
#   bash tests/install/check_install.sh BUILD_DIR PYTHON
set -euo pipefail
build=$1 python=$2
prefix=$(mktemp -d /tmp/demcal_install.XXXXXX)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" > "$prefix.log" 2>&1 || { cat "$prefix.log"; exit 1; }
rm -f "$prefix.log"
fail() { echo "install check: $*" >&2; exit 1; }
[ -x "$prefix/bin/demcal" ] || fail "no bin/demcal under the prefix"
module=$(find "$prefix" -name 'demcal*.so' | head -1)
[ -n "$module" ] || fail "no Python module under the prefix"
for f in share/demcal/examples/python/optuna_mu_r.py share/demcal/experiments/lifting_cylinder/calibrate_mu_r.toml \
         share/demcal/experiments/lifting_cylinder/photo/lab_pile.png share/demcal/experiments/piv_twin/table.py \
         share/demcal/experiments/coverage/table.py share/doc/demcal/LICENSE share/doc/demcal/CITATION.cff; do
  [ -f "$prefix/$f" ] || fail "$f not installed"
done
# every installed script that names the build's binary falls back to DEMCAL or the demcal on PATH
# (issue 30 item 7), and from the installed tree it takes the installed binary
for f in $(grep -rl 'build/release/demcal' "$prefix/share/demcal/experiments" --include='*.sh'); do
  grep -q 'command -v demcal' "$f" || fail "${f#"$prefix"/} calls ./build/release/demcal with no fallback to PATH"
done
line=$(grep -m1 '^DEMCAL=' "$prefix/share/demcal/experiments/piv_twin/run.sh")
got=$(cd "$prefix/share/demcal" && PATH="$prefix/bin:$PATH" bash -c "$line; echo \$DEMCAL")
[ "$got" = "$prefix/bin/demcal" ] || fail "the installed piv_twin/run.sh would run '$got', not $prefix/bin/demcal"
# the installed binary, from an unrelated directory
cd "$prefix"
version=$("$prefix/bin/demcal" --version)
echo "installed binary: demcal $version"
"$prefix/bin/demcal" models | grep -q hertz_mindlin_epsd2 || fail "installed demcal models lists no hertz_mindlin_epsd2"
# the installed module: imported from the prefix, same version as the binary, and working
PYTHONPATH=$(dirname "$module") "$python" - "$prefix" "$version" <<'PY'
import os, sys
import demcal
prefix, version = sys.argv[1], sys.argv[2]
assert os.path.realpath(demcal.__file__).startswith(os.path.realpath(prefix)), demcal.__file__
assert version.startswith(demcal.__version__), (version, demcal.__version__)
names = [i["name"] for i in demcal.inputs("sinkhole")]
assert "rolling_friction" in names, names
try:
    demcal.run_experiment("sinkhole", {"gate_width": -1.0})
except demcal.InputError as e:
    assert "gate_width" in str(e), str(e)
else:
    raise AssertionError("a negative gate width was accepted")
print("installed module:", demcal.__file__, demcal.__version__)
PY
echo "install check: ok ($prefix)"
