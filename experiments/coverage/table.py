# SPDX-License-Identifier: GPL-3.0-or-later
"""The coverage table of a fit (issue 26 item 2) from the twins' result.toml files: per twin the
truth, the answer, the 95 % interval, the simulations' own interval and whether each holds the
truth; then the coverage fraction with its exact (Clopper-Pearson) 95 % binomial interval and the
mean width. Usage: python3 experiments/coverage/table.py <piv|paper|angle|photo> out/coverage/<fit>"""
import math
import pathlib
import sys
import tomllib


def binom_cdf(k, n, p):
    return sum(math.comb(n, i) * p**i * (1 - p) ** (n - i) for i in range(k + 1))


def clopper_pearson(k, n, alpha=0.05):
    def solve(f):  # f increasing in p: the p where f(p) = 0, by bisection
        lo, hi = 0.0, 1.0
        for _ in range(100):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
        return 0.5 * (lo + hi)

    lo = 0.0 if k == 0 else solve(lambda p: (1 - binom_cdf(k - 1, n, p)) - alpha / 2)
    hi = 1.0 if k == n else solve(lambda p: alpha / 2 - binom_cdf(k, n, p))
    return lo, hi


kind, root = sys.argv[1], pathlib.Path(sys.argv[2])
titles = {"piv": "the PIV-field fit (small sinkhole box)",
          "paper": "the PIV-field fit at the paper's geometry (loose, D_t/B = 1)", "angle": "the angle fit (a lab angle as a number)",
          "photo": "the angle fit from a photograph"}
print(f"# Coverage of {titles[kind]}\n")
print("Each twin is a 'lab' test made by demcal with a known mu_r (the truth) on a lab seed that no candidate")
print("uses, calibrated with the committed default settings. `inside`: the 95 % interval holds the truth;")
print("`sim only`: the interval that counts the simulations' noise alone (before issue 26).\n")
print("| twin | truth | lab seed | answer | 95 % interval | inside | sim-only interval | inside (sim only) | identified |")
print("|---|---|---|---|---|---|---|---|---|")
rows = []
for d in sorted(root.glob("twin*"), key=lambda p: int(p.name[4:])):
    res = d / ("calibrate" if kind in ("piv", "paper") else "fit") / "result.toml"
    if not res.exists():
        continue
    text = res.read_text()
    r = tomllib.loads(text)
    f = r.get("fit", r)
    meta = tomllib.loads((d / "twin.toml").read_text()) if (d / "twin.toml").exists() else {}
    truth = meta.get("truth", r.get("known_value", float("nan")))
    seed = meta.get("lab_seed", 1000 + int(d.name[4:]))
    x = f["rolling_friction"]
    lo, hi = f["rolling_friction_ci95"]
    slo, shi = f["rolling_friction_simulation_ci95"]
    inside, sim_inside = lo <= truth <= hi, slo <= truth <= shi
    rows.append((inside, sim_inside, hi - lo, shi - slo))
    print(f"| {d.name[4:]} | {truth:.2f} | {seed} | {x:.3f} | [{lo:.3f}, {hi:.3f}] | {'yes' if inside else 'NO'} | "
          f"[{slo:.3f}, {shi:.3f}] | {'yes' if sim_inside else 'no'} | {'yes' if f['identified'] else 'no'} |")
n = len(rows)
if n:
    k, ks = sum(r[0] for r in rows), sum(r[1] for r in rows)
    clo, chi = clopper_pearson(k, n)
    slo, shi = clopper_pearson(ks, n)
    print(f"\n**Coverage: {k} of {n}** ({k / n:.2f}, exact 95 % binomial interval [{clo:.2f}, {chi:.2f}]); "
          f"mean width {sum(r[2] for r in rows) / n:.3f}.")
    print(f"The simulations-only interval held {ks} of {n} ([{slo:.2f}, {shi:.2f}]), mean width "
          f"{sum(r[3] for r in rows) / n:.3f}.\n")
