"""gaitlab tune's search space is checked like an experiment file, before anything is written: unknown
keys named with a "did you mean", bounds outside the key's declared range, report seeds; exit 2."""

import os
import pathlib
import re
import subprocess
import tempfile
import unittest

from tune_fixture import TINY, smoke_with, tune, tune_args, write_space


class TuneSpaceTest(unittest.TestCase):
    def setUp(self):
        self.dir = pathlib.Path(tempfile.mkdtemp(prefix="gaitlab_tune_space_"))
        self.out = self.dir / "study"

    def refused(self, space, *extra):
        """Runs the study and checks it was refused (exit 2) with nothing written; its stderr."""
        r = tune(space, self.out, "--trials", "1", *extra)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertFalse(self.out.exists(), "a refused study wrote its folder")
        return r.stderr

    def test_unknown_experiment_key_is_named_with_did_you_mean(self):
        space = smoke_with(self.dir, {"dqn.lr:": "dqn.lrr:"})
        line = 1 + space.read_text().splitlines().index(
            next(l for l in space.read_text().splitlines() if l.startswith("  dqn.lrr:")))
        err = self.refused(space)
        self.assertIn(f"{space}:{line}: key 'dqn.lrr': unknown experiment key, did you mean "
                      "'dqn.lr'?", err)

    def test_unknown_setting_and_distribution_are_named_with_did_you_mean(self):
        space = smoke_with(self.dir, {"pruner: median": "prunner: median",
                                      "{uniform: [0.0, 0.6]}": "{unifrom: [0.0, 0.6]}"})
        err = self.refused(space)
        self.assertIn("key 'prunner': unknown setting, did you mean 'pruner'?", err)
        self.assertIn("key 'reward.path': unknown distribution 'unifrom', did you mean 'uniform'?",
                      err)

    def test_bound_outside_the_keys_declared_range_is_refused_with_the_range(self):
        # train.eval_cycles is declared in [1, 1000]; reward.path in [0, 1e6].
        space = smoke_with(self.dir, {"reward.path: {uniform: [0.0, 0.6]}":
                                      "reward.path: {uniform: [-0.5, 0.6]}\n"
                                      "  train.eval_cycles: {int: [0, 4]}"})
        err = self.refused(space)
        self.assertRegex(err, r"key 'reward.path': LOW -0.5 is outside what the key allows: "
                              r".*\[0, 1e\+?0?6\]")
        self.assertRegex(err, r"key 'train.eval_cycles': LOW 0 is outside what the key allows: "
                              r".*\[1, 1000\]")

    def test_distribution_that_does_not_fit_the_key_type_is_refused(self):
        space = smoke_with(self.dir, {"{categorical: [always, accurate]}":
                                      "{uniform: [0, 1]}"})
        self.assertIn("key 'train.torque_start': uniform draws numbers, and this key is string: "
                      "use categorical", self.refused(space))

    def test_a_report_seed_among_the_tuning_seeds_is_refused(self):
        for seeds in ("[1, 101]", "[1, 2, 7]"):
            with self.subTest(seeds=seeds):
                space = smoke_with(self.dir, {"seeds: [1, 2]": f"seeds: {seeds}",
                                              "report_seeds: [101, 102]":
                                              "report_seeds: [101, 7]"})
                seed = "101" if "101" in seeds else "7"
                self.assertIn(f"key 'seeds': seed {seed} is a report seed", self.refused(space))

    def test_the_seed_itself_is_not_a_parameter(self):
        space = smoke_with(self.dir, {"params:\n": "params:\n  seed: {int: [1, 9]}\n"})
        self.assertIn("key 'seed': the seed is not tuned", self.refused(space))

    def test_a_sweep_over_other_keys_is_refused(self):
        sweep = write_space(self.dir, f"extends: {TINY}\nsweep:\n  load.mass_kg: [3, 7]\n",
                            "sweep.yaml")
        r = tune(smoke_with(self.dir), self.out, "--trials", "1", experiment=sweep)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("sweeps load.mass_kg: gaitlab tune takes one experiment", r.stderr)
        self.assertFalse(self.out.exists())

    def test_a_storage_of_another_kind_and_a_bad_study_name_are_usage_errors(self):
        space = smoke_with(self.dir)
        self.assertIn("--storage 'mysql://x@127.0.0.1/db': expected sqlite:///PATH",
                      self.refused(space, "--storage", "mysql://x@127.0.0.1/db"))
        self.assertIn("--study 'a/b': expected letters, digits",
                      self.refused(space, "--study", "a/b"))

    def test_help_docs_and_readme_agree_on_every_flag(self):
        r = subprocess.run(tune_args("x", "y")[:2] + ["--help"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0)
        root = pathlib.Path(__file__).resolve().parents[2]
        docs = (root / "docs/tuning.md").read_text()
        readme = (root / "README.md").read_text()
        # The usage line, as docs/tuning.md and the README's command list write it.
        usage = re.search(r"gaitlab tune EXPERIMENT\.yaml [^`]*?--jobs N\]", docs)
        self.assertIsNotNone(usage)
        self.assertIn(" ".join(usage.group(0).split()), " ".join(readme.split()))
        # Every option --help lists: in that usage line, and in the docs' table with its default.
        options = re.findall(r"^  (--[a-z-]+)(?: (INT:NONNEGATIVE=(\d+)|[A-Z.]+))?",
                             r.stdout, re.M)
        flags = [flag for flag, _, _ in options]
        self.assertEqual(flags, ["--space", "--trials", "--storage", "--study", "--out",
                                 "--no-final-run", "--jobs"])
        self.assertEqual([d for _, _, d in options if d], ["20", "0"])  # --trials, --jobs
        for flag, _, default in options:
            self.assertIn(flag, usage.group(0))
            row = re.search(rf"^\| `{flag}[ `].*$", docs, re.M)
            self.assertIsNotNone(row, f"{flag} has no row in docs/tuning.md's table")
            if default:
                self.assertIn(f"| {default} |", row.group(0), flag)
        # The space's objectives, named alike in all three.
        for objective in ("tracking", "torque_balance", "min_completion"):
            for text in (r.stdout, docs, readme):
                self.assertIn(objective, text)

if __name__ == "__main__":
    unittest.main()
