"""examples/torch_dqn.py with a tiny budget (a smoke test, CleanRL style): it trains, and leaves a run
folder that gaitlab reads. Skipped without torch (python3-torch is optional)."""

import csv
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import unittest

import gaitlab
from fixture import GAITLAB_BIN, QUICKSTART, SOURCE_DIR

try:
    import torch
except ImportError:
    torch = None

TINY = ["train.max_attempts=4", "train.eval_every_attempts=2", "train.eval_cycles=1",
        "eval.cycles=1", "dqn.learning_starts=100", "dqn.batch_size=16"]


@unittest.skipIf(torch is None, "torch is not installed (python3-torch is optional)")
class TorchDqnTest(unittest.TestCase):
    def test_a_tiny_run_leaves_a_run_folder_gaitlab_reads(self):
        with tempfile.TemporaryDirectory() as tmp:
            args = [sys.executable, str(SOURCE_DIR / "examples/torch_dqn.py"), str(QUICKSTART),
                    "--seed", "2", "--out", tmp, "--no-figures"]
            for s in TINY:
                args += ["--set", s]
            subprocess.run(args, check=True, capture_output=True, env=dict(os.environ))
            run = pathlib.Path(tmp) / "quickstart_torch"
            with open(run / "summary.json") as f:
                summary = json.load(f)
            self.assertEqual(summary["name"], "quickstart_torch")
            self.assertEqual(summary["seed"], 2)
            self.assertEqual(summary["train_cycles"], 4)
            self.assertEqual(summary["eval_cycles"], 1)
            self.assertEqual(summary["learner"], "examples/torch_dqn.py")
            with open(run / "train.csv", newline="") as f:
                rows = list(csv.DictReader(f))
            self.assertEqual([int(r["attempt"]) for r in rows], [1, 2, 3, 4])
            self.assertEqual(int(rows[-1]["total_steps"]), summary["train_steps"])
            self.assertTrue(any(r["loss"] != "nan" for r in rows))  # it learned
            self.assertNotEqual(rows[1]["eval_completion"], "nan")  # the evaluation after attempt 2
            self.assertNotEqual(rows[1]["eval_rms_mm"], "nan")  # and its tracking rms
            self.assertEqual(rows[0]["eval_rms_mm"], "nan")
            # The reward's terms close the row, as in gaitlab's own train.csv.
            self.assertEqual(list(rows[0])[-7:], ["reward_reach", "reward_progress", "reward_step",
                                                  "reward_fail", "reward_torque_balance",
                                                  "reward_path", "reward_foot_angle"])
            self.assertTrue((run / "policy.pt").exists())
            self.assertIn("hyperparameters:", (run / "log.txt").read_text())
            env = gaitlab.Env(run / "config.yaml")
            self.assertEqual(env.config["dqn.batch_size"], 16)
            subprocess.run([str(GAITLAB_BIN), "compare", str(run), "--out", tmp, "--no-figures"],
                           check=True, capture_output=True)


if __name__ == "__main__":
    unittest.main()
