# SPDX-License-Identifier: GPL-3.0-or-later
"""The table of the independent-packing PIV twin (results/piv/twin/README.md) from the result.toml
of each truth. Usage: python3 experiments/piv_twin/table.py out/piv_twin > results/piv/twin/README.md"""
import pathlib
import sys
import tomllib

root = pathlib.Path(sys.argv[1])
cfg = tomllib.loads((pathlib.Path(__file__).parent / "calibrate_independent.toml").read_text())
seeds = ", ".join(str(s) for s in cfg["evaluation"]["seeds"])
print("# PIV twin with independent packings\n")
print("Made by `bash experiments/piv_twin/run.sh` (see COMMAND). Each truth is a sinkhole box drained with")
print("the given rolling friction on the lab seed 424242, rendered and measured by demcal's PIV; the")
print(f"candidates drain packings of their own (seeds {seeds}) and are compared as an ensemble mean")
print("(`experiments/piv_twin/calibrate_independent.toml`). Interval (issue 26): the mu_r whose fitted misfit")
print("lies within 1.96 noise of the minimum (the simulations' part), joined with the lab realisation's part,")
print("the spread of the answers of each seed fitted alone (`src/calib/minimum_fit.hpp`).\n")
print("| truth mu_r | recovered | 95 % interval | inside | simulations' part | identified | misfit floor | noise | evaluations | wall (s) |")
print("|---|---|---|---|---|---|---|---|---|---|")
floors = []
notes = []
for d in sorted(root.glob("mu*")):
    r = tomllib.loads((d / "calibrate" / "result.toml").read_text())
    floors.append(r["misfit_floor"])
    wall = sum(float(line.split(",")[-1]) for line in (d / "calibrate" / "evaluations.csv").read_text().splitlines()[1:])
    lo, hi = r["rolling_friction_ci95"]
    slo, shi = r.get("rolling_friction_simulation_ci95", [lo, hi])
    truth = float(d.name[2:])
    print(f"| {d.name[2:]} | {r['rolling_friction']:.3f} | [{lo:.3f}, {hi:.3f}] | {'yes' if lo <= truth <= hi else 'NO'} | "
          f"[{slo:.3f}, {shi:.3f}] | {'yes' if r['identified'] else 'no'} | "
          f"{r['misfit_floor']:.4f} | {r['misfit_noise']:.4f} | {r['evaluations']} | {wall:.0f} |")
    if not r["identified"]:
        notes.append(f"- truth {d.name[2:]}: {r.get('note', 'not identified')}")
if notes:
    print("\nWhere the fit does not identify mu_r, it says why:\n")
    print("\n".join(notes))

own = root / "calibrate" / "result.toml"
if own.exists():
    r = tomllib.loads(own.read_text())
    print(f"\nFor comparison, the first round's fit at truth 0.3 where every candidate drains the truth's own")
    print(f"packing (`experiments/piv_twin/calibrate.toml`, BOBYQA): mu_r = {r['rolling_friction']:.3f}, misfit")
    print(f"{r['best_misfit']:.4f}, {r['evaluations']} evaluations. That misfit floor is what an identical grain")
    ratio = sum(floors) / len(floors) / r["best_misfit"] if floors else float("nan")
    print(f"arrangement gives; with independent packings the floor above is {ratio:.1f}x higher, and the answer")
    print("has to come with the range the realisation noise cannot tell apart.")
zw = root / "mu0.3" / "calibrate_zncc" / "result.toml"
if zw.exists():
    r = tomllib.loads(zw.read_text())
    lo, hi = r["rolling_friction_ci95"]
    print("\nWith the subsets weighted by the lab PIV's own noise (`zncc_weights = true`: weight 1 / max(1 - ZNCC, 1e-3),")
    print(f"`result_truth0.3_zncc_weights.toml`), truth 0.3 gives {r['rolling_friction']:.3f} [{lo:.3f}, {hi:.3f}]"
          f"{'' if r['identified'] else ' (not identified)'} against the unweighted fit above. The weights favour the")
    print("subsets the PIV matches best: on these rendered frames the nearly still grains far from the gate (ZNCC about")
    print("0.999 beyond 40 mm against 0.90-0.98 above the gate at 30 ms, so weights up to 100 times larger). The")
    print("committed fits leave the subsets unweighted.")
print("\nPictures: `misfit_vs_mu_r_truth<mu>.png` (every evaluation with its noise bar, the parabola over")
print("the values it was fitted to, the floor + 1.96 noise line, the truth as a dashed line; `[output] known_value`).")
print("Per-truth results: `result_truth<mu>.toml` (`known_value_inside` says whether the interval holds the truth).")
print("\n## Where the information is\n")
print("`information_truth<mu>.md` / `.png`: for each part of the misfit (frame k x zone: `gate` |x| < B/2,")
print("`flanks` up to 3B/2, `outside`), the range of the ensemble's part error over the candidates against")
print("its seed noise. Per truth, the parts that tell the candidates apart best and least:\n")
print("| truth mu_r | strongest parts (range / noise) | weakest parts (range / noise) |")
print("|---|---|---|")
for d in sorted(root.glob("mu*")):
    info = d / "calibrate" / "information.md"
    if not info.exists():
        continue
    parts = []
    for line in info.read_text().splitlines():
        f = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(f) == 6 and f[0].startswith("term"):
            try:
                parts.append((float(f[4]), f[1]))
            except ValueError:
                pass
    parts.sort(reverse=True)
    fmt = lambda ps: ", ".join(f"{n} {r:.3g}" for r, n in ps)
    print(f"| {d.name[2:]} | {fmt(parts[:3])} | {fmt(parts[-3:])} |")
print("\nThe displacement beyond the flanks carries the most information about mu_r relative to its")
print("realisation noise, the gate zone the least: there the part error stays high for every candidate")
print("(its minimum over the candidates is 2 to 8 times the outside zone's) and varies from packing to")
print("packing. The case file can weight the parts (`frame_weights`, `zone_weights` of the [[objective]]).")

