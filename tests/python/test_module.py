# SPDX-License-Identifier: GPL-3.0-or-later
"""The Python module demcal (src/python/module.cpp), on tiny scenes. Run by ctest (python.module)
with PYTHONPATH at build/<preset>/python; DEMCAL_EXE names the CLI, to compare messages with it."""
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import demcal

SOURCE = os.environ.get("DEMCAL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
EXE = os.environ.get("DEMCAL_EXE", "demcal")

TINY = {  # the tiny cylinder of the CI tests: D = 20 mm, 15 mm of sand
    "diameter": 0.020,
    "fill_height": 0.015,
    "lift_speed": 0.05,
    "friction": 0.4,
    "prep_friction": 0.4,
    "prep_rolling_friction": 0.3,
}


def tiny_study(seeds=(1,)):
    return {
        "experiment": {"lifting_cylinder": dict(TINY)},
        "evaluation": {"seeds": list(seeds)},
        "objective": [{"kind": "measurement", "experiment": "lifting_cylinder",
                       "measurement": "aor_silhouette_deg", "target": 20.0, "scale": 1.0}],
        "parameter": [{"name": "rolling_friction", "lo": 0.0, "hi": 1.0}],
    }


class Registry(unittest.TestCase):
    def test_version_and_experiments(self):
        self.assertTrue(demcal.__version__.startswith("0."))
        names = [e["name"] for e in demcal.experiments()]
        self.assertEqual(names, ["lifting_cylinder", "sinkhole"])

    def test_inputs_carry_units_and_ranges(self):
        inputs = {i["name"]: i for i in demcal.inputs("lifting_cylinder")}
        mu_r = inputs["rolling_friction"]
        self.assertEqual(mu_r["unit"], "-")
        self.assertEqual(mu_r["lo"], 0.0)
        self.assertGreater(mu_r["hi"], 0.0)
        self.assertEqual(inputs["diameter"]["unit"], "m")

    def test_unknown_experiment_names_the_known_ones(self):
        with self.assertRaises(demcal.InputError) as c:
            demcal.run_experiment("rotating_drum", {})
        self.assertIn("unknown experiment 'rotating_drum'", str(c.exception))
        self.assertIn("lifting_cylinder", str(c.exception))
        self.assertTrue(issubclass(demcal.InputError, ValueError))

    def test_out_of_range_input_raises_the_message_the_cli_prints(self):
        with self.assertRaises(demcal.InputError) as c:
            demcal.run_experiment("lifting_cylinder", {"rolling_friction": -0.2})
        message = str(c.exception)
        self.assertIn("value -0.2 is outside the physical range", message)
        message = message[message.index("value -0.2"):]
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "bad.toml")
            with open(path, "w") as f:
                f.write("[experiment.lifting_cylinder]\nrolling_friction = -0.2\n"
                        "[[objective]]\nkind = \"angle_of_repose\"\nexperiment = \"lifting_cylinder\"\ntarget = 30.0\n"
                        "[[parameter]]\nname = \"friction\"\nlo = 0.1\nhi = 0.9\n")
            cli = subprocess.run([EXE, "calibrate", path, "-o", os.path.join(d, "out")], capture_output=True, text=True)
            self.assertEqual(cli.returncode, 2, cli.stderr)
            with self.assertRaises(demcal.InputError) as b:
                demcal.evaluate_batch(path, [{"friction": 0.4}])
            self.assertIn(str(b.exception), cli.stderr)
            self.assertIn(message, str(b.exception))

    def test_true_duplicate_seeds_and_an_unwritable_packing_dir_are_refused_before_any_run(self):
        # issue 30 item 20: each ran (True as 1.0, seed 1 twice, nothing kept and no word of it)
        with self.assertRaises(demcal.InputError) as c:
            demcal.run_experiment("lifting_cylinder", {"rolling_friction": True})
        self.assertIn("expected a number, not <class 'bool'> (True is not 1.0 here)", str(c.exception))
        with self.assertRaises(demcal.InputError) as c:
            demcal.run_experiment("lifting_cylinder", dict(TINY), seeds=[1, 2, 1])
        self.assertIn("seed 1 is listed twice (positions 1 and 3)", str(c.exception))
        with tempfile.TemporaryDirectory() as d:
            blocker = os.path.join(d, "a_file")
            open(blocker, "w").close()
            with self.assertRaises(demcal.InputError) as c:
                demcal.run_experiment("lifting_cylinder", dict(TINY), packing_dir=os.path.join(blocker, "packings"))
            self.assertIn("cannot be written", str(c.exception))

    def test_a_point_naming_no_input_is_refused(self):
        with self.assertRaises(demcal.InputError) as c:
            demcal.evaluate_batch(tiny_study(), [{"rolling_fricton": 0.3}])
        self.assertIn("'rolling_fricton' is not an input", str(c.exception))


class Runs(unittest.TestCase):
    def test_run_experiment_returns_measurements_and_arrays_with_the_gil_released(self):
        stages = []
        ticks = [0]
        out = {}

        def work():
            out["runs"] = demcal.run_experiment("lifting_cylinder", dict(TINY, rolling_friction=0.3), seeds=[3],
                                                progress=lambda p: stages.append(p["stage"]))

        t = threading.Thread(target=work)
        t.start()
        while t.is_alive():  # the main thread keeps running while the simulation does
            ticks[0] += 1
            time.sleep(0.01)
        t.join()
        self.assertGreater(ticks[0], 20)
        (r,) = out["runs"]
        self.assertFalse(r["failed"], r["message"])
        self.assertEqual(r["seed"], 3)
        for k in ("aor_silhouette_deg", "aor_profile_deg", "aor_cone_deg"):
            self.assertIn(k, r["scalars"])
        self.assertTrue(5.0 < r["scalars"]["aor_silhouette_deg"] < 60.0)
        pos = r["state"]["position"]
        self.assertEqual(pos.ndim, 2)
        self.assertEqual(pos.shape[1], 3)
        self.assertEqual(pos.shape[0], r["state"]["radius"].shape[0])
        self.assertGreater(pos.shape[0], 50)
        self.assertIn("lift", " ".join(stages))

    def test_evaluate_batch_runs_points_side_by_side_and_returns_failures(self):
        with tempfile.TemporaryDirectory() as d:
            # friction is no parameter of the study: -1 is not refused up front, it fails in its run
            pts = [{"rolling_friction": 0.2, "friction": 0.4}, {"rolling_friction": 0.2, "friction": -1.0},
                   {"rolling_friction": 0.2, "friction": 0.4}]
            res = demcal.evaluate_batch(tiny_study(), pts, packing_dir=d, progress=False)
            self.assertEqual(len(res), 3)
            self.assertFalse(res[0]["failed"], res[0]["message"])
            self.assertTrue(res[1]["failed"])
            self.assertIn("outside the physical range", res[1]["message"])
            # the same point and seed give the same bits (reproducible from inputs and seed)
            self.assertEqual(res[0]["objective"], res[2]["objective"])
            a = res[0]["measurements"]["lifting_cylinder.aor_silhouette_deg"][0]
            self.assertAlmostEqual(res[0]["objective"], (a - 20.0) ** 2, places=9)
            self.assertEqual(res[0]["x"], {"rolling_friction": 0.2, "friction": 0.4})
            # the packing was kept and reads back as a checkpoint
            files = [f for f in os.listdir(d) if f.endswith(".h5")]
            self.assertTrue(files, os.listdir(d))
            state = demcal.read_checkpoint(os.path.join(d, files[0]))
            self.assertEqual(state["position"].shape[1], 3)
            self.assertGreater(state["position"].shape[0], 50)


class Control(unittest.TestCase):
    """Issue 30 items 5 and 6: progress with fraction and ETA, a stop within a second on Ctrl-C or
    when the callback raises, bad progress and out-of-range points refused before any run."""

    def test_progress_says_the_fraction_done_and_an_eta(self):
        reports = []
        demcal.run_experiment("lifting_cylinder", dict(TINY, rolling_friction=0.3), seeds=[1, 2], parallel_runs=1,
                              progress=reports.append)
        self.assertTrue(reports)
        for k in ("seed", "stage", "time", "done", "total", "unit", "fraction", "elapsed_s", "eta_s"):
            self.assertIn(k, reports[0])
        self.assertEqual(reports[0]["total"], 2)
        self.assertEqual(reports[0]["unit"], "seeds")
        self.assertEqual(reports[0]["done"], 0)
        self.assertIsNone(reports[0]["eta_s"])
        later = [r for r in reports if r["seed"] == 2]  # one seed at a time: seed 1 has ended
        self.assertTrue(later)
        self.assertEqual(later[-1]["done"], 1)
        self.assertAlmostEqual(later[-1]["fraction"], 0.5)
        self.assertGreater(later[-1]["eta_s"], 0.0)
        self.assertGreaterEqual(later[-1]["elapsed_s"], reports[0]["elapsed_s"])

    def test_a_progress_that_is_not_callable_is_refused_before_the_run(self):
        t0 = time.monotonic()
        with self.assertRaises(demcal.InputError) as c:
            demcal.run_experiment("lifting_cylinder", dict(TINY), progress=42)
        self.assertIn("progress: expected None", str(c.exception))
        self.assertLess(time.monotonic() - t0, 1.0)  # nothing ran
        with self.assertRaises(demcal.InputError):
            demcal.evaluate_batch(tiny_study(), [{"rolling_friction": 0.2}], progress="yes")

    def test_a_callback_that_raises_stops_the_run_at_once(self):
        calls = []

        def stop(p):
            calls.append(time.monotonic())
            raise RuntimeError("enough")

        with self.assertRaises(RuntimeError) as c:
            demcal.run_experiment("lifting_cylinder", dict(TINY), seeds=[1, 2, 3], progress=stop)
        latency = time.monotonic() - calls[0]
        self.assertEqual(str(c.exception), "enough")
        self.assertEqual(len(calls), 1)  # never called again
        self.assertLess(latency, 2.0)  # a run of this scene takes about 10 s; it stopped after one step

    def test_ctrl_c_raises_keyboard_interrupt_within_a_second(self):
        sent = []

        def interrupt():
            sent.append(time.monotonic())
            os.kill(os.getpid(), signal.SIGINT)

        timer = threading.Timer(0.5, interrupt)
        timer.start()
        try:
            with self.assertRaises(KeyboardInterrupt):
                demcal.run_experiment("lifting_cylinder", dict(TINY), seeds=[1, 2], progress=False)
        finally:
            timer.cancel()
        self.assertTrue(sent)
        self.assertLess(time.monotonic() - sent[0], 1.0)
        # and the module runs again afterwards (the stop request is the call's own)
        (r,) = demcal.evaluate_batch(tiny_study(), [{"rolling_friction": 0.2}], progress=False)
        self.assertFalse(r["failed"], r["message"])

    def test_batch_points_outside_a_parameters_range_are_refused_not_run(self):
        for bad in (5.0, -0.1):
            with self.assertRaises(demcal.InputError) as c:
                demcal.evaluate_batch(tiny_study(), [{"rolling_friction": 0.2}, {"rolling_friction": bad}])
            self.assertIn("point 2: rolling_friction = %g is outside the study's range [0, 1]" % bad, str(c.exception))
        with self.assertRaises(demcal.InputError) as c:
            demcal.evaluate_batch(tiny_study(), [{"rolling_friction": True}])
        self.assertIn("must be a number", str(c.exception))


class RunStudy(unittest.TestCase):
    """demcal.run_study runs the command line's code: the same files as the CLI, and what they say."""

    SWEEP = {
        "test": dict(TINY, rolling_friction=0.3),
        "evaluation": {"seeds": [1]},
        "sweep": {"axis": [{"parameter": "rolling_friction", "values": [0.3]}]},
    }

    def test_a_sweep_dict_writes_what_the_cli_writes_and_returns_its_table(self):
        with tempfile.TemporaryDirectory() as d:
            r = demcal.run_study(self.SWEEP, out=os.path.join(d, "py"))
            self.assertEqual(r["method"], "sweep")
            self.assertEqual(r["status"], 0)
            self.assertIn("sweep.csv", r["files"])
            table = r["result"]
            self.assertEqual(table["rolling_friction"], [0.3])
            self.assertGreater(table["aor_mean_deg"][0], 10.0)
            # the same study through the CLI: the same table but for the wall time (last column)
            study = os.path.join(d, "s.toml")
            with open(study, "w") as f:
                f.write("[test]\n" + "".join(f"{k} = {v}\n" for k, v in self.SWEEP["test"].items()))
                f.write("[evaluation]\nseeds = [1]\n[sweep]\n[[sweep.axis]]\n"
                        "parameter = \"rolling_friction\"\nvalues = [0.3]\n")
            subprocess.run([EXE, "sweep", study, "-o", os.path.join(d, "cli"), "-q"], check=True)

            def strip(path):
                with open(path) as f:
                    return [line.rsplit(",", 1)[0] for line in f]

            self.assertEqual(strip(os.path.join(d, "py", "sweep.csv")), strip(os.path.join(d, "cli", "sweep.csv")))

    def test_bad_input_raises_the_clis_message_and_an_unknown_method_is_refused(self):
        with tempfile.TemporaryDirectory() as d:
            bad = dict(self.SWEEP, evaluation={"seeds": [1, 1]})
            with self.assertRaisesRegex(demcal.InputError, "seeds must differ"):
                demcal.run_study(bad, out=d)
            with self.assertRaisesRegex(demcal.InputError, "known: auto, calibrate"):
                demcal.run_study(self.SWEEP, out=d, method="fit")
            with self.assertRaisesRegex(demcal.InputError, "give run_study"):
                demcal.run_study({"test": dict(TINY), "sweep": {}})


class Readers(unittest.TestCase):
    def test_read_evaluation_log_of_a_cli_calibration(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "study.toml")
            with open(path, "w") as f:
                f.write("[experiment.lifting_cylinder]\n")
                for k, v in TINY.items():
                    f.write(f"{k} = {v}\n")
                f.write("[evaluation]\nseeds = [1]\n[[objective]]\nkind = \"measurement\"\n"
                        "experiment = \"lifting_cylinder\"\nmeasurement = \"aor_silhouette_deg\"\ntarget = 20.0\n"
                        "[[parameter]]\nname = \"rolling_friction\"\nlo = 0.0\nhi = 1.0\ninitial = 0.3\n"
                        "[calibration]\nalgorithm = \"bobyqa\"\nmax_evaluations = 2\n")
            cli = subprocess.run([EXE, "calibrate", path, "-o", os.path.join(d, "out")], capture_output=True, text=True)
            self.assertEqual(cli.returncode, 0, cli.stdout + cli.stderr)
            log = demcal.read_evaluation_log(os.path.join(d, "out", "fit.log.h5"))
            self.assertEqual(log["parameter_names"], ["rolling_friction"])
            self.assertEqual(len(log["evaluations"]), 2)
            e = log["evaluations"][0]
            self.assertEqual(e["x"], {"rolling_friction": 0.3})
            a = e["measurements"]["lifting_cylinder.aor_silhouette_deg"][0]
            self.assertAlmostEqual(e["objective"], (a - 20.0) ** 2, places=9)
            # the module gives the same bits for the same point (CLI and module share the engine)
            r = demcal.evaluate_batch(path, [{"rolling_friction": 0.3}], progress=False)[0]
            self.assertEqual(r["objective"], e["objective"])

    def test_readers_refuse_what_is_not_theirs(self):
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "nothing.h5")
            with self.assertRaises(demcal.InputError):
                demcal.read_checkpoint(p)
            with self.assertRaises(demcal.InputError):
                demcal.read_evaluation_log(p)


class Interpreter(unittest.TestCase):
    def test_an_interpreter_without_numpy_is_told_at_import_not_after_a_run(self):
        # numpy hidden (sys.modules["numpy"] = None makes its import fail, as in a python3 without it)
        code = "import sys; sys.modules['numpy'] = None\nimport demcal"
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=dict(os.environ))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("ImportError: demcal needs numpy, which this interpreter (" + sys.executable, r.stderr)
        self.assertIn("/usr/bin/python3", r.stderr)


class OptunaExample(unittest.TestCase):
    def test_the_optuna_example_runs_with_a_small_budget(self):
        example = os.path.join(SOURCE, "examples", "python", "optuna_mu_r.py")
        r = subprocess.run([sys.executable, example, "--trials", "2", "--batch", "2", "--seeds", "1"],
                           capture_output=True, text=True, env=dict(os.environ))
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("best: mu_r = ", r.stdout)
        best = float(r.stdout.split("best: mu_r = ")[1].split(",")[0])
        self.assertTrue(0.0 <= best <= 1.0)
        trials = [line for line in r.stdout.splitlines() if line.startswith("  [")]
        self.assertEqual(len(trials), 4, r.stdout)


if __name__ == "__main__":
    unittest.main()
