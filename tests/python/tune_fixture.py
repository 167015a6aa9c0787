"""What gaitlab tune's tests share: the smoke experiment and space, running `gaitlab tune`, and reading
a study back through Optuna (the storage is the record, not the worker's report)."""

import json
import os
import pathlib
import subprocess
import textwrap

import optuna

from fixture import GAITLAB_BIN, SOURCE_DIR

TINY = SOURCE_DIR / "experiments/tune/tiny.yaml"
SMOKE = SOURCE_DIR / "experiments/tune/smoke.yaml"
# A trial of the smoke space trains twice for a few seconds; a worker never takes minutes.
TIMEOUT_S = 600


def tune_args(space, out, *extra, experiment=TINY):
    return [str(GAITLAB_BIN), "tune", str(experiment), "--space", str(space), "--out", str(out),
            *extra]


def tune(space, out, *extra, experiment=TINY):
    """Runs gaitlab tune to its end: the CompletedProcess (text)."""
    return subprocess.run(tune_args(space, out, *extra, experiment=experiment),
                          capture_output=True, text=True, timeout=TIMEOUT_S)


def write_space(folder, text, name="space.yaml"):
    path = pathlib.Path(folder) / name
    path.write_text(textwrap.dedent(text))
    return path


def smoke_with(folder, replace=None, name="space.yaml"):
    """The smoke space with lines replaced ({old: new}), in folder."""
    text = SMOKE.read_text()
    for old, new in (replace or {}).items():
        assert old in text, old
        text = text.replace(old, new)
    return write_space(folder, text, name)


def load_study(storage, name):
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna.load_study(study_name=name, storage=storage)


def trial_table(study, states=(optuna.trial.TrialState.COMPLETE,)):
    """{number: (params as sorted items, value)} of the trials in `states`."""
    return {t.number: (tuple(sorted(t.params.items())), t.value)
            for t in study.get_trials(deepcopy=False) if t.state in states}


def read_json(path):
    with open(path) as f:
        return json.load(f)
