#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Where the time goes and how far the memory limit is (issue 29 item 3). Writes
# results/bench/profile.md:
#   1. a sampling profile (perf record, cpu-clock: this VM exposes no hardware counters) of the
#      standard scene (`demcal bench`'s 20,000-sphere slab, 3000 steps on 1 thread) and of a
#      drainage (the loose D_t/B = 1 sinkhole case run from its kept packing on 1 thread, with
#      every output it writes), each symbol put in one share: neighbour search, pair contacts
#      (overlap test, gather into the SIMD block, scatter), contact laws (the SIMD lanes), walls,
#      integration, output, the rest;
#   2. the bytes a step moves at least (`demcal bench`'s model) against this machine's bandwidth
#      (bench/stream_triad.cpp, a STREAM-like triad) at the cache level the step's arrays live in.
#
#   bash bench/profile.sh          (about 5 minutes on 2 cores; perf from Debian's linux-perf)
# The binaries are $DEMCAL (default ./build/release/demcal) and $STREAM (build/release/demcal_stream);
# the table goes to $OUT (default results/bench/profile.md), e.g. an older build's:
#   DEMCAL=/path/to/old/demcal OUT=results/bench/profile_d44f573.md bash bench/profile.sh
set -euo pipefail
cd "$(dirname "$0")/.."
DEMCAL=${DEMCAL:-./build/release/demcal}
STREAM=${STREAM:-./build/release/demcal_stream}
command -v perf > /dev/null || { echo "installing linux-perf"; apt-get install -y -qq --no-install-recommends linux-perf; }
[ -x "$DEMCAL" ] && [ -x "$STREAM" ] || bash scripts/setup
OUT=${OUT:-results/bench/profile.md}
work=out/profile
mkdir -p "$work" "$(dirname "$OUT")"

# the standard scene, settled once (the cache bench/clones.sh uses too)
"$DEMCAL" bench --particles 20000 --steps 1 -t 1 --cache out/bench_clones/cache > /dev/null
slab=$(ls out/bench_clones/cache/standard_slab_n20000_*.h5 | head -1)
std_cmd="demcal bench --from $slab --steps 3000 -t 1"
perf record -q -F 999 -o "$work/standard.data" -- "$DEMCAL" bench --from "$slab" --steps 3000 -t 1 \
  > "$work/standard.txt" 2> "$work/standard.perf.txt"

# the drainage: the loose D_t/B = 1 case from its packing, made first (not profiled) on the same
# thread count by this build (a case's packing key holds the code version and the threads); the
# packing fit's log is taken from out/sinkhole/loose_dt1 where there is one (its evaluations replayed)
case_cfg=experiments/sinkhole_trapdoor/loose_dt1.toml
drain=$work/loose_dt1
rm -rf "$drain" && mkdir -p "$drain"
[ -f out/sinkhole/loose_dt1/packing_fit.log.h5 ] && cp out/sinkhole/loose_dt1/packing_fit.log.h5 "$drain/"
"$DEMCAL" run "$case_cfg" -o "$drain" --resume --packing-only -t 1 -q > "$work/drain_packing.txt"
drain_cmd="demcal run $case_cfg -o $drain --resume -t 1"
perf record -q -F 999 -o "$work/drain.data" -- "$DEMCAL" run "$case_cfg" -o "$drain" --resume -t 1 -q \
  > "$work/drain.txt" 2> "$work/drain.perf.txt"

for s in standard drain; do
  perf report -i "$work/$s.data" --no-children --sort symbol --stdio 2> /dev/null > "$work/$s.report.txt"
done
"$STREAM" --repeats 20 > "$work/stream.md"

python3 - "$work" "$std_cmd" "$drain_cmd" "$("$DEMCAL" --version)" > "$OUT" << 'EOF'
import re, sys, subprocess, datetime
work, std_cmd, drain_cmd, version = sys.argv[1:5]
# one share per symbol: the first pattern that matches it
shares = [
    ("neighbour search (rebuild, cell grid, pair list, history carried over, sorting)",
     r"rebuild|build_pair_list|CellGrid|carry_history|permute|stable_sort|__merge|__insertion|set_chunks"),
    ("contact laws (the SIMD lanes of pairs and walls)", r"_batch(_v[34]|_base)?\b|evaluate_contact|evaluate_batch"),
    ("pair contacts (overlap test, gather into the block, scatter of forces)", r"Simulation::contact_forces"),
    ("walls (candidates, touch test, geometry)", r"wall_forces|wall_touch|wall_geometry"),
    ("integration (the half kicks and the drift)", r"Simulation::step\b"),
    ("output (PIV fields, snapshots, pictures, HDF5, series)",
     r"demcal::io::|demcal::piv::|demcal::measure::|H5|cairo|png|deflate|inflate|zlib|_cairo|pixman|Observer|snapshot|"
     r"correlat|icgn|reference_subset|experiments::"),
]
def table(path):
    got = {name: 0.0 for name, _ in shares}
    other = 0.0
    tops = []
    for line in open(path):
        m = re.match(r"\s+([0-9.]+)%\s+\[(.)\]\s+(.*?)\s*(-\s+-\s*)?$", line)
        if not m: continue
        p, sym = float(m.group(1)), m.group(3)
        tops.append((p, sym))
        for name, pat in shares:
            if m.group(2) == "." and re.search(pat, sym):
                got[name] += p
                break
        else:
            other += p
    return got, other, tops[:8]
out = []
out.append("# Where the time goes, and how far the memory limit is\n")
out.append(f"Made by `bash bench/profile.sh` on {datetime.date.today()}, {subprocess.getoutput('nproc')} cores, "
           f"demcal {version}. Profiles: `perf record -F 999` (cpu-clock samples: this VM exposes no hardware "
           "counters, so cache misses and memory traffic are not measured but modelled below), one thread, each "
           "symbol in the first share its name matches (bench/profile.sh). Inlined code counts in its caller.\n")
res = {}
for key, cmd in (("standard", std_cmd), ("drain", drain_cmd)):
    res[key] = table(f"{work}/{key}.report.txt")
out.append("| share of the samples | the standard scene | a drainage |")
out.append("|---|---|---|")
for name, _ in shares:
    out.append(f"| {name} | {res['standard'][0][name]:.1f} % | {res['drain'][0][name]:.1f} % |")
out.append(f"| the rest (start-up, reading the state, kernel, OpenMP, libc) | {res['standard'][1]:.1f} % | "
           f"{res['drain'][1]:.1f} % |\n")
out.append(f"- the standard scene: `{std_cmd}`")
out.append(f"- a drainage: `{drain_cmd}` (the packing kept; its re-equilibration, the drainage and every output)\n")
for key, title in (("standard", "the standard scene"), ("drain", "the drainage")):
    out.append(f"Largest symbols, {title}:\n")
    out.append("| samples | symbol |\n|---|---|")
    for p, sym in res[key][2]:
        out.append(f"| {p:.2f} % | `{sym}` |")
    out.append("")
bench = open(f"{work}/standard.txt").read()
rate = re.search(r"particle_steps_per_second: ([0-9.e+]+)", bench).group(1)
found = re.search(r"memory moved per particle-step.*", bench)
if not found:  # a build older than the traffic model: the profile alone
    print("\n".join(out + [f"The standard scene on 1 thread: {float(rate) / 1e6:.2f} M particle-steps/s "
                            "(this build does not print the bytes a step moves)."]))
    sys.exit(0)
traffic = found.group(0)
out.append("## The memory limit\n")
out.append(f"The standard scene on 1 thread: {float(rate) / 1e6:.2f} M particle-steps/s; {traffic}.\n")
out.append("This machine's triad (`build/release/demcal_stream --repeats 20`, bench/stream_triad.cpp; 24 bytes "
           "per element as STREAM counts them):\n")
stream = open(f"{work}/stream.md").read()
out.append(stream)
gbs = float(re.search(r"([0-9.]+) GB/s at this rate", traffic).group(1))
mib = float(re.search(r"hold ([0-9.]+) MiB", traffic).group(1))
tri = {(int(t), int(k)): float(g) for t, k, g in re.findall(r"\| (\d+) \| (\d+) \| ([0-9.]+) \|", stream)}
cache, dram = tri[(1, 4096)], tri[(1, 262144)]
out.append(f"\nThe step's arrays ({mib:.1f} MiB) fit in this CPU's caches: one thread's triad on 3 arrays of 4 MiB "
           f"(12 MiB) moves {cache:.0f} GB/s; demcal's {gbs:.2f} GB/s at least is {100 * gbs / cache:.0f} % of that, and "
           f"{100 * gbs / dram:.0f} % of what the triad gets from main memory ({dram:.0f} GB/s). " +
           ("The step is not bound by bandwidth: its time goes to the latency of the partners' loads and to "
            "instructions, the shares above." if gbs < 0.5 * cache else
            "The step is near the bandwidth of the level its arrays live in."))
print("\n".join(out))
EOF
cat "$OUT"
