"""gaitlab tune's workers sharing one PostgreSQL study (the server of the TunePostgres fixture,
tests/tune_postgres.sh, on 127.0.0.1): two workers finish the study one worker makes, up to the order
of the trials, none lost or run twice; a worker killed with kill -9 leaves its trial failed and a
study the next worker resumes."""

import os
import pathlib
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

import optuna

from tune_fixture import TIMEOUT_S, load_study, smoke_with, trial_table, tune, tune_args

COMPLETE = optuna.trial.TrialState.COMPLETE
PRUNED = optuna.trial.TrialState.PRUNED
FAIL = optuna.trial.TrialState.FAIL
RUNNING = optuna.trial.TrialState.RUNNING


def server_url():
    folder = pathlib.Path(os.environ["GAITLAB_TEST_PG_DIR"])
    port = (folder / "port").read_text().strip()
    return f"postgresql://gaitlab@127.0.0.1:{port}/gaitlab_test"


class TunePostgresTest(unittest.TestCase):
    def setUp(self):
        self.dir = pathlib.Path(tempfile.mkdtemp(prefix="gaitlab_tune_pg_"))
        self.url = server_url()
        # No pruner: whether a trial is pruned depends on which trials finished before it, and so
        # on the workers' timing; without one a trial's result depends on its number only.
        self.space = smoke_with(self.dir, {"pruner: median": "pruner: none"})

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_two_workers_make_the_study_one_worker_makes(self):
        n = 6
        args = ["--trials", str(n), "--storage", self.url, "--study", "shared", "--no-final-run"]
        workers = [subprocess.Popen(tune_args(self.space, self.dir / f"worker{i}", *args),
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                   for i in range(2)]
        for w in workers:
            _, err = w.communicate(timeout=TIMEOUT_S)
            self.assertEqual(w.returncode, 0, err)
        one = tune(self.space, self.dir / "alone", "--trials", str(n), "--storage", self.url,
                   "--study", "alone", "--no-final-run")
        self.assertEqual(one.returncode, 0, one.stderr)

        shared = load_study(self.url, "shared")
        # A worker that found the study full when its trial was made marks that trial failed as
        # over budget, before it draws or trains anything, and ends.
        extra = [t for t in shared.get_trials() if t.user_attrs.get("over_budget")]
        self.assertTrue(all(t.state == FAIL and not t.params for t in extra), extra)
        trials = [t for t in shared.get_trials() if t not in extra]
        self.assertEqual(sorted(t.number for t in trials), list(range(n)), "a trial lost or extra")
        self.assertTrue(all(t.state == COMPLETE for t in trials), [t.state for t in trials])
        # Each trial ran once, each worker ran some of them.
        self.assertEqual(len({t.user_attrs["worker"] for t in trials}), 2)
        params = [tuple(sorted(t.params.items())) for t in trials]
        self.assertEqual(len(set(params)), n, "two trials drew the same point")
        # The same study as one worker's: the same points with the same objectives.
        alone = trial_table(load_study(self.url, "alone"))
        self.assertEqual(sorted(trial_table(shared).values()), sorted(alone.values()))

    def test_a_killed_workers_trial_is_failed_and_the_study_resumes(self):
        space = smoke_with(self.dir, {"pruner: median": "pruner: none",
                                      "params:": "heartbeat_s: 1\nparams:"})
        args = ["--trials", "3", "--storage", self.url, "--study", "killed", "--no-final-run"]
        out = self.dir / "study"
        worker = subprocess.Popen(tune_args(space, out, *args), stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        # Kill it mid-trial: once its first trial is running and has started training.
        deadline = time.monotonic() + TIMEOUT_S
        while not (out / "trials/0/seed=1/config.yaml").exists():
            self.assertIsNone(worker.poll(), "the worker ended before its first trial trained")
            self.assertLess(time.monotonic(), deadline)
            time.sleep(0.05)
        os.kill(worker.pid, signal.SIGKILL)
        worker.wait()
        study = load_study(self.url, "killed")
        self.assertEqual([t.state for t in study.get_trials()], [RUNNING])
        # Its study loop died with it (no orphan finishes the trial), and once the heartbeat is
        # stale (3 heartbeats of 1 s) the next worker marks the trial failed and goes on.
        time.sleep(4)
        self.assertEqual([t.state for t in load_study(self.url, "killed").get_trials()], [RUNNING])
        r = tune(space, out, *args)
        self.assertEqual(r.returncode, 0, r.stderr)
        trials = load_study(self.url, "killed").get_trials()
        self.assertEqual(trials[0].state, FAIL)
        self.assertEqual([t.state for t in trials[1:]], [COMPLETE] * 3)
        self.assertEqual([t.number for t in trials], [0, 1, 2, 3])
        self.assertTrue(all(t.value is not None for t in trials[1:]))


if __name__ == "__main__":
    unittest.main()
