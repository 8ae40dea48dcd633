#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Every clone of the hot kernels is vectorised at its width (issue 29): in the disassembly of the
# demcal binary, each x86-64-v3 clone of the contact laws' block paths (epsd2_batch_v3, cdt_batch_v3,
# hooke_batch_v3 for pairs, the *_law_batch_v3 of walls) and of the PIV kernels (icgn_v3, reference_subset_v3) holds packed-double
# arithmetic on ymm registers (AVX2, 4 doubles), and each v4 clone on zmm (AVX-512, 8 doubles).
# Before the fix the v3 clones of the laws held no ymm register at all (scalar vmulsd / vaddsd).
# Usage: check_clone_width.sh <demcal binary>; skipped (77) without objdump or clones.
set -euo pipefail
bin=$1
command -v objdump > /dev/null || { echo "objdump not found: skipped"; exit 77; }
dis=$(mktemp)
trap 'rm -f "$dis"' EXIT
objdump -d --no-show-raw-insn -C "$bin" > "$dis"
grep -q 'epsd2_batch_v3' "$dis" || { echo "no kernel clones in this build (native or sanitizer): skipped"; exit 77; }
fail=0
for k in epsd2_batch cdt_batch hooke_batch epsd2_law_batch cdt_law_batch hooke_law_batch icgn reference_subset; do
  for v in v3:ymm v4:zmm; do
    clone=${k}_${v%%:*} reg=${v##*:}
    # the largest function of that name (the kernel, not a thunk): its packed-double arithmetic on reg
    n=$(awk -v name="$clone(" -v reg="%$reg" '
      /^[0-9a-f]+ </ { inside = index($0, "::" name) > 0; if (inside) { count = 0; ++fn } next }
      inside && /v(add|sub|mul|div|sqrt|max|min)pd/ && index($0, reg) { count++; if (count > best) best = count }
      END { print best + 0 }' "$dis")
    printf '%-22s packed-double %s arithmetic: %d\n' "$clone" "$reg" "$n"
    [ "$n" -ge 16 ] || { echo "  FAIL: $clone is not vectorised at its width"; fail=1; }
  done
done
exit $fail
