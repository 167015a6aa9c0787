"""gaitlab tune on one machine (SQLite): the study folder's report and best.yaml, a study that exists
with another space, an unreachable database, and the trainer's evaluation callback the pruner uses."""

import hashlib
import pathlib
import shutil
import socket
import tempfile
import unittest

import optuna

import gaitlab
from gaitlab import _core
from tune_fixture import (TINY, load_study, read_json, smoke_with, trial_table, tune)

STUDY = "smoke"


def sha256(path):
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


class TuneStudyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = pathlib.Path(tempfile.mkdtemp(prefix="gaitlab_tune_study_"))
        cls.out = cls.dir / "study"
        cls.space = smoke_with(cls.dir)
        cls.tuned = tune(cls.space, cls.out, "--trials", "4", "--study", STUDY, "--jobs", "2")
        cls.storage = f"sqlite:///{cls.out / 'study.db'}"

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_the_study_holds_its_trials_and_the_folder_reports_them(self):
        self.assertEqual(self.tuned.returncode, 0, self.tuned.stderr)
        study = load_study(self.storage, STUDY)
        finished = [t for t in study.get_trials() if t.state in (
            optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)]
        self.assertEqual(len(finished), 4)
        record = read_json(self.out / "trials.json")
        self.assertEqual(sorted(t["number"] for t in record["trials"]), [0, 1, 2, 3])
        rows = (self.out / "trials.csv").read_text().splitlines()
        self.assertEqual(len(rows), 5)
        self.assertIn("dqn.lr", rows[0])
        report = (self.out / "report.md").read_text()
        self.assertIn("| trial | state | objective | seed 1 | seed 2 |", report)
        self.assertTrue((self.out / "history.png").stat().st_size > 0)
        # Every completed trial's objective is its worst seed's score, each seed's from the trainer.
        for t in study.get_trials():
            if t.state == optuna.trial.TrialState.COMPLETE:
                scores = t.user_attrs["scores"]
                self.assertEqual(sorted(scores), ["1", "2"])
                self.assertEqual(t.value, min(scores.values()))
                self.assertTrue((self.out / "trials" / str(t.number) / "seed=2/policy.ckpt")
                                .exists())

    def test_best_yaml_extends_the_base_sets_only_the_chosen_keys_and_loads_back(self):
        self.assertEqual(self.tuned.returncode, 0, self.tuned.stderr)
        study = load_study(self.storage, STUDY)
        best = study.best_trial
        text = (self.out / "best.yaml").read_text()
        keys = [line.split(":")[0] for line in text.splitlines()
                if line and not line.startswith("#")]
        self.assertEqual(keys, ["extends", "name", *best.params])
        extends = next(l for l in text.splitlines() if l.startswith("extends:")).split(": ")[1]
        self.assertEqual((self.out / extends).resolve(), TINY.resolve())
        config = gaitlab.Env(self.out / "best.yaml").config
        for key, value in best.params.items():
            self.assertEqual(config[key], value, key)
        # The base's other keys come through extends unchanged.
        self.assertEqual(config["train.max_attempts"], gaitlab.Env(TINY).config["train.max_attempts"])
        # Then the best trial ran on the space's report seeds.
        for seed in (101, 102):
            summary = self.out / f"{STUDY}_best/seed={seed}/summary.json"
            self.assertTrue(summary.exists(), f"{summary}: {self.tuned.stderr[-2000:]}")

    def test_a_study_name_that_exists_with_another_space_is_refused_nothing_stored_changed(self):
        self.assertEqual(self.tuned.returncode, 0, self.tuned.stderr)
        db = self.out / "study.db"
        before = (sha256(db), trial_table(load_study(self.storage, STUDY)))
        other = smoke_with(self.dir, {"[1.0e-4, 3.0e-3]": "[1.0e-4, 1.0e-2]"}, "other.yaml")
        r = tune(other, self.out, "--trials", "6", "--study", STUDY, "--no-final-run")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(f"study '{STUDY}' in sqlite:///{db} was made with another space (it "
                      "differs in params.dqn.lr)", r.stderr)
        self.assertIn("nothing stored was changed", r.stderr)
        self.assertEqual((sha256(db), trial_table(load_study(self.storage, STUDY))), before)

    def test_an_unreachable_database_is_named(self):
        with socket.socket() as s:  # a port nothing listens on: bound, never listening
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
            url = f"postgresql://gaitlab:secret@127.0.0.1:{port}/gaitlab_test"
            r = tune(self.space, self.dir / "unreachable", "--trials", "1", "--storage", url,
                     "--no-final-run")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(f"--storage postgresql://gaitlab:***@127.0.0.1:{port}/gaitlab_test: cannot "
                      "open the database", r.stderr)
        self.assertIn(str(port), r.stderr.split("cannot open the database")[1])
        self.assertNotIn("secret", r.stderr)


class TrainerCallbackTest(unittest.TestCase):
    """The trainer reports its validation score at every greedy evaluation, and stops when told."""

    def setUp(self):
        self.dir = pathlib.Path(tempfile.mkdtemp(prefix="gaitlab_tune_train_"))

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_every_evaluation_is_reported_with_the_best_so_far(self):
        reports = []
        result = _core.train(str(TINY), ["seed=1"], str(self.dir / "run"),
                             lambda r: reports.append(r) or True)
        # train.max_attempts 12, train.eval_every_attempts 4: evaluations at 4, 8 and 12.
        self.assertEqual([r["attempt"] for r in reports], [4, 8, 12])
        self.assertFalse(result["stopped"])
        self.assertEqual(result["attempts"], 12)
        best = (-1.0, 0.0, 0.0)
        for r in reports:
            if r["completion"] > best[0] or (r["completion"] == best[0] and r["rms_mm"] < best[1]):
                best = (r["completion"], r["rms_mm"], r["torque_diff_nm"])
            # The kept policy's torque difference is that of the evaluation it was kept by.
            self.assertEqual((r["best_completion"], r["best_rms_mm"], r["best_torque_diff_nm"]),
                             best)
            self.assertGreater(r["torque_diff_nm"], 0.0)
        # The last policy competes at the end too: the result's best is at least the last report's.
        self.assertGreaterEqual(result["best_completion"], reports[-1]["best_completion"])
        self.assertTrue((self.dir / "run/policy.ckpt").exists())

    def test_false_ends_training_at_that_evaluation(self):
        reports = []
        result = _core.train(str(TINY), ["seed=1"], str(self.dir / "run"),
                             lambda r: reports.append(r) or len(reports) < 2)
        self.assertEqual([r["attempt"] for r in reports], [4, 8])
        self.assertTrue(result["stopped"])
        self.assertEqual(result["attempts"], 8)
        self.assertEqual(result["best_completion"], reports[-1]["best_completion"])

    def test_an_exception_in_the_callback_ends_training_and_propagates(self):
        def fail(_):
            raise ZeroDivisionError("from the callback")
        with self.assertRaisesRegex(ZeroDivisionError, "from the callback"):
            _core.train(str(TINY), ["seed=1"], str(self.dir / "run"), fail)

    def test_a_sweep_is_refused(self):
        sweep = self.dir / "sweep.yaml"
        sweep.write_text(f"extends: {TINY}\nsweep:\n  seed: [1, 2]\n")
        with self.assertRaisesRegex(ValueError, "is a sweep of 2 variants"):
            _core.train(str(sweep), [], str(self.dir / "run"), None)


if __name__ == "__main__":
    unittest.main()
