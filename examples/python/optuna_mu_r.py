#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Fit the rolling friction mu_r of a lifting-cylinder test to a target angle of repose with Optuna,
through the demcal Python module (no TOML file, no CLI, no CSV).

    /usr/bin/python3 examples/python/optuna_mu_r.py                      # 12 trials, 2 seeds, the tiny cylinder
    /usr/bin/python3 examples/python/optuna_mu_r.py --trials 3 --seeds 1 # the CI's budget

The interpreter that works is Debian's /usr/bin/python3: `bash scripts/setup` installs numpy and
Optuna for it (python3-numpy, python3-optuna) and links the demcal module into it; a pyenv or venv
python3 earlier on PATH has neither unless you install them there.

Each trial asks demcal.evaluate_batch for `--batch` candidates at once (they run side by side on
the cores, with the GIL released); the misfit is the calibration engine's "measurement" objective,
((mean silhouette angle over the seeds - target) / scale)^2. The packings are made once per seed and
re-used by every candidate (common random numbers; --packings). Optuna's TPE sampler is seeded,
and demcal's runs depend only on their inputs and seeds, so the whole study is reproducible.
The answer printed is Optuna's best trial; a calibrated value to quote needs its uncertainty too:
`demcal calibrate` gives that (root fit with a confidence interval), this example shows the API.
"""
import argparse
import math
import os
import sys
import tempfile

import demcal  # raises ImportError naming the interpreter where numpy is missing

try:
    import optuna
except ImportError:
    sys.exit(f"optuna_mu_r.py: this interpreter ({sys.executable}) cannot import optuna; run it with "
             "/usr/bin/python3 (python3-optuna, installed by bash scripts/setup) or install optuna there")


def study(target, scale, seeds):
    """The calibration-engine study as a dict (the same keys as a `demcal calibrate` TOML file)."""
    return {
        "experiment": {
            "lifting_cylinder": {  # the tiny cylinder: D = 20 mm, 15 mm of sand (about 300 spheres)
                "diameter": 0.020,
                "fill_height": 0.015,
                "lift_speed": 0.05,
                "friction": 0.4,
                "prep_friction": 0.4,
                "prep_rolling_friction": 0.3,
            }
        },
        "evaluation": {"seeds": list(seeds)},
        "objective": [
            {
                "kind": "measurement",
                "experiment": "lifting_cylinder",
                "measurement": "aor_silhouette_deg",
                "target": target,
                "scale": scale,
            }
        ],
        "parameter": [{"name": "rolling_friction", "lo": 0.0, "hi": 1.0}],
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=12, help="Optuna trials (each asks --batch candidates)")
    ap.add_argument("--batch", type=int, default=2, help="candidates evaluated side by side per trial")
    ap.add_argument("--seeds", type=int, default=2, help="random packings per candidate")
    ap.add_argument("--target", type=float, default=20.0, help="target silhouette angle, deg")
    ap.add_argument("--scale", type=float, default=1.0, help="deg: one unit of misfit")
    ap.add_argument("--packings", default=None, help="where the packings are kept (default: a temporary folder)")
    ap.add_argument("--sampler-seed", type=int, default=1)
    a = ap.parse_args(argv)

    s = study(a.target, a.scale, range(1, a.seeds + 1))
    packings = a.packings or tempfile.mkdtemp(prefix="demcal_optuna_packings_")
    os.makedirs(packings, exist_ok=True)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    opt = optuna.create_study(direction="minimize", sampler=optuna.samplers.TPESampler(seed=a.sampler_seed))
    print(f"demcal {demcal.__version__}: Optuna TPE on mu_r in [0, 1], target {a.target} deg, "
          f"{a.seeds} seed(s), {a.trials} x {a.batch} candidates")
    done = 0
    while done < a.trials * a.batch:
        n = min(a.batch, a.trials * a.batch - done)
        trials = [opt.ask({"rolling_friction": optuna.distributions.FloatDistribution(0.0, 1.0)}) for _ in range(n)]
        results = demcal.evaluate_batch(s, [t.params for t in trials], packing_dir=packings, progress=False)
        for t, r in zip(trials, results):
            done += 1
            if r["failed"]:  # returned, not raised: tell Optuna and go on
                print(f"  [{done}] mu_r = {t.params['rolling_friction']:.4f}  FAILED: {r['message']}")
                opt.tell(t, state=optuna.trial.TrialState.FAIL)
                continue
            angles = r["measurements"]["lifting_cylinder.aor_silhouette_deg"]
            mean = sum(angles) / len(angles)
            opt.tell(t, r["objective"])
            print(f"  [{done}] mu_r = {t.params['rolling_friction']:.4f}  AoR {mean:.2f} deg  "
                  f"misfit {r['objective']:.4g} (+- {r['noise']:.2g})  {r['wall_seconds']:.1f} s")
    completed = [t for t in opt.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if not completed:
        print("no trial finished", file=sys.stderr)
        return 3
    best = opt.best_trial
    print(f"best: mu_r = {best.params['rolling_friction']:.4f}, misfit {best.value:.4g} "
          f"({len(completed)} of {len(opt.trials)} trials finished)")
    return 0 if math.isfinite(best.value) else 3


if __name__ == "__main__":
    sys.exit(main())
