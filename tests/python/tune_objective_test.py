"""gaitlab tune's objectives and its resume across tool versions: `objective: torque_balance` scores
each seed's validation torque-difference reduction against the same seed trained without the term
(trained once per study), constrained on completion; a study made before the tool gained a key
resumes when the key takes its default, and is refused when a key differs."""

import pathlib
import shutil
import tempfile
import unittest

import optuna
import yaml

from gaitlab import _core
from gaitlab.tune import experiment_difference, torque_score
from tune_fixture import TINY, load_study, read_json, smoke_with, trial_table, tune, write_space

STUDY = "objective"


class TorqueScoreTest(unittest.TestCase):
    def test_the_reduction_counts_only_with_the_completion_reached(self):
        self.assertAlmostEqual(torque_score(1.0, 4.5, 6.0, 1.0), 0.25)
        self.assertAlmostEqual(torque_score(1.0, 7.5, 6.0, 1.0), -0.25)
        self.assertEqual(torque_score(1.0, 30.0, 6.0, 1.0), -1.0)  # floored: D five times D₀
        # A seed short of min_completion scores under every seed that reaches it, and higher the
        # closer it comes.
        short, shorter = torque_score(0.9, 1.0, 6.0, 1.0), torque_score(0.5, 1.0, 6.0, 1.0)
        self.assertLess(short, torque_score(1.0, 30.0, 6.0, 1.0))
        self.assertLess(shorter, short)
        self.assertAlmostEqual(short, -2.1)
        self.assertAlmostEqual(torque_score(0.8, 3.0, 6.0, 0.8), 0.5)
        self.assertEqual(torque_score(1.0, float("nan"), 6.0, 1.0), -1.0)


class ExperimentDifferenceTest(unittest.TestCase):
    DEFAULTS = "train:\n  max_attempts: 300\n  torque_ramp_attempts: 0\nload:\n  model_kg: .nan\n"

    def test_only_keys_that_change_a_trial_count(self):
        now = "name: a\ntrain:\n  max_attempts: 12\n  torque_ramp_attempts: 0\n"
        # The study's experiment lacks a key the tool gained since, which takes its default.
        self.assertEqual(experiment_difference("name: b\ntrain:\n  max_attempts: 12\n", now,
                                               self.DEFAULTS), "")
        # An unset number (NaN) is the same as itself.
        self.assertEqual(experiment_difference("load:\n  model_kg: .nan\n",
                                               "load:\n  model_kg: .nan\n", self.DEFAULTS), "")
        self.assertEqual(experiment_difference(
            "train:\n  max_attempts: 20\n", now, self.DEFAULTS), "it differs in train.max_attempts")
        self.assertEqual(experiment_difference(
            "train:\n  max_attempts: 12\n", now.replace("ramp_attempts: 0", "ramp_attempts: 50"),
            self.DEFAULTS), "it sets train.torque_ramp_attempts: 50, which the study's experiment "
                            "had no key for")
        # A key the tool dropped is not a difference (today's loader refuses it in a file).
        self.assertEqual(experiment_difference(now + "retired: 1\n", now, self.DEFAULTS), "")


class TorqueObjectiveStudyTest(unittest.TestCase):
    """A tiny study with the torque objective: its baselines, and each trial's value from them."""

    @classmethod
    def setUpClass(cls):
        cls.dir = pathlib.Path(tempfile.mkdtemp(prefix="gaitlab_tune_torque_"))
        cls.out = cls.dir / "study"
        # min_completion 0: nothing is learnt in the tiny experiment's seconds, every seed counts.
        cls.space = smoke_with(cls.dir, {
            "pruner: median": "pruner: none\nobjective: torque_balance\nmin_completion: 0.0",
            "  reward.path: {uniform: [0.0, 0.6]}": "  reward.torque_balance: {uniform: [0.5, 4]}"})
        cls.tuned = tune(cls.space, cls.out, "--trials", "2", "--study", STUDY, "--no-final-run")
        cls.storage = f"sqlite:///{cls.out / 'study.db'}"

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_each_seed_is_trained_once_without_the_term_and_stored(self):
        self.assertEqual(self.tuned.returncode, 0, self.tuned.stderr)
        attrs = load_study(self.storage, STUDY).user_attrs
        for seed in (1, 2):
            stored = attrs[f"gaitlab_baseline_seed_{seed}"]
            self.assertGreater(stored["torque_diff_nm"], 0.0)
            self.assertTrue((self.out / f"baseline/seed={seed}/policy.ckpt").exists())
            self.assertEqual(self.tuned.stderr.count(f"baseline: seed {seed} "), 1)
        # The baseline is the trainer's own verdict on the seed without the term.
        again = _core.train(str(TINY), ["reward.torque_balance=0", "seed=1"],
                            str(self.dir / "again"), None)
        self.assertEqual(again["best_torque_diff_nm"],
                         attrs["gaitlab_baseline_seed_1"]["torque_diff_nm"])
        self.assertEqual(read_json(self.out / "trials.json")["baseline"]["1"],
                         attrs["gaitlab_baseline_seed_1"])

    def test_a_trials_value_is_its_worst_seeds_reduction_against_that_seed(self):
        self.assertEqual(self.tuned.returncode, 0, self.tuned.stderr)
        study = load_study(self.storage, STUDY)
        complete = [t for t in study.get_trials() if t.state == optuna.trial.TrialState.COMPLETE]
        self.assertGreaterEqual(len(complete), 2)  # 3 once the resume test has run
        for t in complete:
            scores = {}
            for seed, v in t.user_attrs["verdicts"].items():
                base = study.user_attrs[f"gaitlab_baseline_seed_{seed}"]["torque_diff_nm"]
                scores[seed] = torque_score(v["completion"], v["torque_diff_nm"], base, 0.0)
                self.assertAlmostEqual(scores[seed], 1.0 - v["torque_diff_nm"] / base)
            self.assertEqual(t.user_attrs["scores"], scores)
            self.assertEqual(t.value, min(scores.values()))
        report = (self.out / "report.md").read_text()
        self.assertIn("torque-difference reduction against the seed without the term", report)
        base = study.user_attrs["gaitlab_baseline_seed_1"]["torque_diff_nm"]
        self.assertIn(f"seed 1 D₀ {base:.3f} N·m", report)

    def test_a_resumed_study_keeps_its_baselines(self):
        self.assertEqual(self.tuned.returncode, 0, self.tuned.stderr)
        before = load_study(self.storage, STUDY).user_attrs
        r = tune(self.space, self.out, "--trials", "3", "--study", STUDY, "--no-final-run")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertNotIn("baseline:", r.stderr)
        study = load_study(self.storage, STUDY)
        self.assertEqual(study.user_attrs, before)
        self.assertEqual(len(trial_table(study)), 3)


class ResumeAcrossVersionsTest(unittest.TestCase):
    """A study whose stored experiment predates a key (as if made by an older gaitlab)."""

    def setUp(self):
        self.dir = pathlib.Path(tempfile.mkdtemp(prefix="gaitlab_tune_resume_"))
        self.out = self.dir / "study"
        self.space = smoke_with(self.dir)
        r = tune(self.space, self.out, "--trials", "1", "--study", STUDY, "--no-final-run")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.storage = f"sqlite:///{self.out / 'study.db'}"

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def store_experiment(self, edit):
        """Rewrites the study's record of its experiment with edit(mapping)."""
        storage = optuna.storages.RDBStorage(self.storage)
        study_id = storage.get_study_id_from_name(STUDY)
        experiment = yaml.safe_load(storage.get_study_user_attrs(study_id)["gaitlab_experiment"])
        edit(experiment)
        storage.set_study_user_attr(study_id, "gaitlab_experiment", yaml.safe_dump(experiment))
        storage.remove_session()

    def test_a_key_the_tool_gained_at_its_default_resumes(self):
        self.store_experiment(lambda e: e["train"].pop("torque_ramp_attempts"))
        r = tune(self.space, self.out, "--trials", "2", "--study", STUDY, "--no-final-run")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(len(trial_table(load_study(self.storage, STUDY))), 2)

    def test_a_gained_key_set_otherwise_or_a_changed_key_is_refused_nothing_changed(self):
        self.store_experiment(lambda e: e["train"].pop("torque_ramp_attempts"))
        before = trial_table(load_study(self.storage, STUDY))
        ramp = write_space(self.dir, f"extends: {TINY}\ntrain:\n  torque_ramp_attempts: 50\n",
                           "ramp.yaml")
        r = tune(self.space, self.out, "--trials", "2", "--study", STUDY, "--no-final-run",
                 experiment=ramp)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("was made with another experiment (it sets train.torque_ramp_attempts: 50, "
                      "which the study's experiment had no key for)", r.stderr)
        self.store_experiment(lambda e: e["train"].update(max_attempts=13))
        r = tune(self.space, self.out, "--trials", "2", "--study", STUDY, "--no-final-run")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("was made with another experiment (it differs in train.max_attempts)",
                      r.stderr)
        self.assertIn("nothing stored was changed", r.stderr)
        self.assertEqual(trial_table(load_study(self.storage, STUDY)), before)


if __name__ == "__main__":
    unittest.main()
