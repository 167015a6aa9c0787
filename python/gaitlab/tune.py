"""The study loop of ``gaitlab tune`` on Optuna (docs/tuning.md): ``gaitlab tune`` checks the
experiment and the space, then runs ``python3 -m gaitlab.tune JOB`` with JOB as JSON, and draws the
report from the ``trials.json`` this leaves.

A trial trains the experiment once per tuning seed through ``gaitlab._core.train`` (the C++
trainer, in this process, with the GIL released while it trains, so that Optuna's heartbeat thread
goes on) and scores the worst seed. The trainer reports its validation score at every greedy
evaluation; the pruner may stop the trial there. Every worker, on one machine or many, runs the
same command against one storage (a SQLite file, or PostgreSQL through Optuna's RDB storage):
Optuna shares the study, nothing else schedules.

Exit codes: 0 done, 1 a failure at run time, 2 a bad storage or study (nothing stored changed).
"""

import json
import math
import os
import re
import socket
import sys
import time
import warnings
import zlib

import optuna
import yaml

from gaitlab import _core

# The trainer keeps the policy with the best completion, then the lowest rms (train.select_on): as
# one number, completion minus rms/10 m, so that the rms (never 1 m on a completed cycle) only
# breaks ties between equal completions. A failed evaluation's rms counts as 1 m.
_RMS_PER_COMPLETION_MM = 10000.0
_WORST_RMS_MM = 1000.0
# A trial of a combination the experiment's rules refuse fails; this many in a row end the worker.
_MAX_FAILS_IN_A_ROW = 5
_STORAGE_ATTEMPTS = 3


class StudyError(Exception):
    """A storage or study the worker cannot use as given (exit 2)."""


def score(completion, rms_mm):
    """The objective of one seed (maximised): completion − rms_mm / 10000."""
    rms = rms_mm if rms_mm is not None and math.isfinite(rms_mm) else _WORST_RMS_MM
    return max(completion, 0.0) - min(rms, _WORST_RMS_MM) / _RMS_PER_COMPLETION_MM


def torque_score(completion, torque_diff_nm, baseline_nm, min_completion):
    """The torque_balance objective of one seed (maximised): the reduction of its validation torque
    difference against the same seed without the term, 1 − D / D₀, floored at −1 (D twice D₀), when
    the validation completion reaches min_completion; below it, −2 − the completion missing, under
    every seed that reaches it (and higher the closer it comes)."""
    if completion < min_completion:
        return -2.0 - (min_completion - max(completion, 0.0))
    if torque_diff_nm is None or baseline_nm is None or not (
            math.isfinite(torque_diff_nm) and baseline_nm > 0):
        return -1.0
    return max(1.0 - torque_diff_nm / baseline_nm, -1.0)


class Objective:
    """One seed's objective from the trainer's verdict on its best policy (the policy it keeps):
    the space's `objective`, against the seed's baseline for torque_balance."""

    def __init__(self, space, baselines):
        self.kind = space.get("objective", "tracking")
        self.min_completion = space.get("min_completion", 1.0)
        self.baselines = baselines  # {seed (str): the seed without the term's torque_diff_nm}

    def __call__(self, seed, best):
        if self.kind == "torque_balance":
            return torque_score(best["best_completion"], best["best_torque_diff_nm"],
                                self.baselines[str(seed)], self.min_completion)
        return score(best["best_completion"], best["best_rms_mm"])


def masked(url):
    """The storage URL with any password hidden, for messages."""
    return re.sub(r"//([^:/@]+):[^@]*@", r"//\1:***@", url)


def _derived_seed(seed, number, name):
    return zlib.crc32(f"{seed}/{number}/{name}".encode()) & 0x7FFFFFFF


class TrialSeededSampler(optuna.samplers.BaseSampler):
    """Draws each parameter from a generator seeded by (sampler_seed, trial number, parameter):
    uniformly (``random``, and TPE's first ``startup`` trials) or by TPE over the trials finished
    when the trial starts. A trial's draws depend on its number (and, for TPE, on the history),
    never on which worker runs it: with ``random`` two workers make the same study as one, up to
    the order of the trials, and two workers never draw the same point from one seed."""

    def __init__(self, kind, seed, startup):
        self._kind, self._seed, self._startup = kind, seed, startup

    def infer_relative_search_space(self, study, trial):
        return {}

    def sample_relative(self, study, trial, search_space):
        return {}

    def sample_independent(self, study, trial, name, distribution):
        seed = _derived_seed(self._seed, trial.number, name)
        if self._kind == "random" or trial.number < self._startup:
            sampler = optuna.samplers.RandomSampler(seed=seed)
        else:
            sampler = optuna.samplers.TPESampler(n_startup_trials=0, seed=seed)
        return sampler.sample_independent(study, trial, name, distribution)


def make_pruner(space):
    kind, least = space["pruner"], space["pruner_min_evaluations"]
    if kind == "median":
        return optuna.pruners.MedianPruner(n_startup_trials=max(1, space["startup_trials"]),
                                           n_warmup_steps=least)
    if kind == "successive_halving":
        return optuna.pruners.SuccessiveHalvingPruner(min_resource=least)
    return optuna.pruners.NopPruner()


def open_storage(url, heartbeat_s):
    """Optuna's RDB storage at url, with heartbeats; a database it cannot reach is a StudyError.
    Workers that start together on a fresh database race to make its tables: one that lost tries
    again."""
    connect = {"connect_timeout": 10} if url.startswith("postgresql") else {"timeout": 60}
    for attempt in range(_STORAGE_ATTEMPTS):
        try:
            return optuna.storages.RDBStorage(url, engine_kwargs={"connect_args": connect},
                                              heartbeat_interval=max(1, round(heartbeat_s)),
                                              grace_period=max(3, round(3 * heartbeat_s)))
        except Exception as e:  # sqlalchemy's OperationalError, a missing driver, a bad URL
            if attempt + 1 < _STORAGE_ATTEMPTS:
                time.sleep(1.0)
                continue
            first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
            raise StudyError(f"--storage {masked(url)}: cannot open the database: {first}") \
                from None


def open_study(job, storage):
    """The job's study, created if missing; refused (StudyError, nothing changed) when it exists
    with another space or experiment."""
    name = job["study"]
    record = {"gaitlab_space": json.dumps(job["space"], sort_keys=True),
              "gaitlab_experiment": job["experiment_yaml"]}
    try:
        existing = storage.get_study_id_from_name(name)
    except KeyError:
        existing = None
    if existing is not None:
        attrs = storage.get_study_user_attrs(existing)
        for key, what in (("gaitlab_space", "space"), ("gaitlab_experiment", "experiment")):
            if key not in attrs or attrs[key] == record[key]:
                continue
            differs = (_space_difference(attrs[key], record[key]) if what == "space" else
                       experiment_difference(attrs[key], record[key], job["defaults_yaml"]))
            if differs:
                raise StudyError(
                    f"study '{name}' in {masked(job['storage'])} was made with another {what} "
                    f"({differs}): give another --study, or the {what} it was made with; "
                    "nothing stored was changed")
        if attrs and not all(key in attrs for key in record):
            raise StudyError(f"study '{name}' in {masked(job['storage'])} is not a gaitlab "
                             "study: give another --study; nothing stored was changed")
    study = optuna.create_study(study_name=name, storage=storage, direction="maximize",
                                sampler=TrialSeededSampler(job["space"]["sampler"],
                                                           job["space"]["sampler_seed"],
                                                           job["space"]["startup_trials"]),
                                pruner=make_pruner(job["space"]), load_if_exists=True)
    for key, value in record.items():
        if key not in study.user_attrs:
            study.set_user_attr(key, value)  # two workers starting together write the same
    return study


def _flat(node, prefix=""):
    """A resolved experiment's YAML mapping as {dotted key: value}."""
    if not isinstance(node, dict):
        return {prefix: node}
    flat = {}
    for key, value in node.items():
        flat.update(_flat(value, f"{prefix}.{key}" if prefix else str(key)))
    return flat


def _same(x, y):
    """Equal values, a NaN (an unset number, `.nan`) equal to a NaN."""
    return json.dumps(x, sort_keys=True, default=str) == json.dumps(y, sort_keys=True, default=str)


def experiment_difference(then, now, defaults):
    """How the experiment a study was made with (its resolved YAML, `then`) differs from this one
    (`now`), in what changes a trial: "" when it does not. A key of both that differs counts; a key
    only `now` has (the tool gained it after the study was made) counts unless it takes its
    default, which is the behaviour of a tool without the key; a key only `then` has (the tool
    dropped it) does not, the loader refusing such a key in today's files. The name and
    description change no trial."""
    a, b, d = (_flat(yaml.safe_load(text) or {}) for text in (then, now, defaults))
    keys = [k for k in sorted(set(a) | set(b)) if k not in ("name", "description")]
    changed = [k for k in keys if k in a and k in b and not _same(a[k], b[k])]
    gained = [k for k in keys if k not in a and k in b and (k not in d or not _same(b[k], d[k]))]
    parts = []
    if changed:
        parts.append("it differs in " + ", ".join(changed))
    if gained:
        parts.append("it sets " + ", ".join(f"{k}: {b[k]}" for k in gained) +
                     ", which the study's experiment had no key for")
    return "; ".join(parts)


def _space_difference(then, now):
    a, b = json.loads(then), json.loads(now)
    keys = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    if "params" in keys:
        pa = {p["key"]: p for p in a.get("params", [])}
        pb = {p["key"]: p for p in b.get("params", [])}
        changed = [k for k in sorted(set(pa) | set(pb)) if pa.get(k) != pb.get(k)]
        keys = [k for k in keys if k != "params"] + [f"params.{k}" for k in changed]
    return "it differs in " + ", ".join(keys)


def suggest(trial, param):
    key, dist = param["key"], param["distribution"]
    if dist == "uniform":
        return trial.suggest_float(key, param["low"], param["high"])
    if dist == "log_uniform":
        return trial.suggest_float(key, param["low"], param["high"], log=True)
    if dist == "int":
        return trial.suggest_int(key, int(param["low"]), int(param["high"]))
    return trial.suggest_categorical(key, param["choices"])


class OverBudget(Exception):
    """Another worker took the study's last trial while this one asked for its own."""


def objective(job, trial):
    space = job["space"]
    done_before = sum(1 for t in trial.study.get_trials(deepcopy=False)
                      if t.number < trial.number and t.state != optuna.trial.TrialState.FAIL)
    if done_before >= job["trials"]:
        trial.set_user_attr("over_budget", True)
        raise OverBudget()
    trial.set_user_attr("worker", f"{socket.gethostname()}:{os.getpid()}")
    sets = [f"{p['key']}={suggest(trial, p)}" for p in space["params"]]
    seed_score = Objective(space, job.get("baselines", {}))
    finished, verdicts = {}, {}
    step = 0
    seed = None

    def on_evaluation(report):
        nonlocal step
        step += 1
        # The worst seed so far: the finished seeds' scores and this seed's best policy yet.
        now = seed_score(seed, report)
        trial.report(min([now, *finished.values()]), step)
        return not trial.should_prune()

    for seed in space["seeds"]:
        run_dir = os.path.join(job["out"], "trials", str(trial.number), f"seed={seed}")
        result = _core.train(job["experiment"], sets + [f"seed={seed}"], run_dir, on_evaluation)
        if result["stopped"]:
            trial.set_user_attr("scores", finished)
            print(f"trial {trial.number}: pruned at evaluation {step} (seed {seed})",
                  file=sys.stderr, flush=True)
            raise optuna.TrialPruned()
        finished[str(seed)] = seed_score(seed, result)
        verdicts[str(seed)] = _verdict(result)
        trial.set_user_attr("scores", finished)
        trial.set_user_attr("verdicts", verdicts)
    value = min(finished.values())
    print(f"trial {trial.number}: {value:.4f} (worst of seeds {', '.join(finished)})",
          file=sys.stderr, flush=True)
    return value


def _verdict(result):
    """What the trainer kept a seed's best policy by, and its torque difference (validation)."""
    return {"completion": result["best_completion"], "rms_mm": _finite(result["best_rms_mm"]),
            "torque_diff_nm": _finite(result["best_torque_diff_nm"])}


_BASELINE_ATTR = "gaitlab_baseline_seed_"


def baselines(job, study):
    """torque_balance: each tuning seed's validation torque difference without the term (the
    experiment with reward.torque_balance 0, none of the space's keys), trained once per study and
    stored in it ({seed: torque_diff_nm}). A worker trains the seeds the study lacks; two workers
    starting together may both train one, and store the same (the training is deterministic)."""
    if job["space"].get("objective", "tracking") != "torque_balance":
        return {}
    found = {}
    for seed in job["space"]["seeds"]:
        key = f"{_BASELINE_ATTR}{seed}"
        stored = study.user_attrs.get(key)
        if stored is None:
            run_dir = os.path.join(job["out"], "baseline", f"seed={seed}")
            print(f"baseline: seed {seed} without the torque term (reward.torque_balance=0)",
                  file=sys.stderr, flush=True)
            result = _core.train(job["experiment"], ["reward.torque_balance=0", f"seed={seed}"],
                                 run_dir, None)
            stored = _verdict(result)
            study.set_user_attr(key, stored)
        found[str(seed)] = stored["torque_diff_nm"]
    return found


def budget_left(study, trials):
    """Trials this worker may still start: the study holds `trials` that are not failed (running
    ones count: their workers live; a dead worker's are marked failed once its heartbeat is
    stale)."""
    optuna.storages.fail_stale_trials(study)
    alive = sum(1 for t in study.get_trials(deepcopy=False)
                if t.state != optuna.trial.TrialState.FAIL)
    return trials - alive


def write_json_atomic(path, data):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(data, f, indent=1, allow_nan=False, default=str)
    os.replace(tmp, path)


def _finite(x):
    return x if x is not None and math.isfinite(x) else None


def write_record(job, study):
    """trials.json and importance.json in the study folder: what `gaitlab tune` reports."""
    trials = []
    for t in study.get_trials(deepcopy=False):
        last = t.intermediate_values[max(t.intermediate_values)] if t.intermediate_values else None
        trials.append({
            "number": t.number, "state": t.state.name,
            "value": _finite(t.value if t.value is not None else None),
            "last_reported": _finite(last), "evaluations": len(t.intermediate_values),
            "params": t.params, "scores": t.user_attrs.get("scores", {}),
            "verdicts": t.user_attrs.get("verdicts", {}),
            "worker": t.user_attrs.get("worker", ""),
            "duration_s": t.duration.total_seconds() if t.duration else None})
    complete = [t for t in study.get_trials(deepcopy=False)
                if t.state == optuna.trial.TrialState.COMPLETE]
    best = study.best_trial.number if complete else None
    baseline = {k[len(_BASELINE_ATTR):]: v for k, v in study.user_attrs.items()
                if k.startswith(_BASELINE_ATTR)}
    write_json_atomic(os.path.join(job["out"], "trials.json"),
                      {"study": job["study"], "storage": masked(job["storage"]),
                       "direction": "maximize", "best": best, "baseline": baseline,
                       "trials": trials})
    importance = {}
    if len(complete) >= 2 and len(job["space"]["params"]) >= 1:
        try:
            importance = {"evaluator": "fANOVA",
                          "importance": optuna.importance.get_param_importances(study)}
        except Exception as e:  # too few distinct trials, or no evaluator available
            importance = {"error": str(e).strip().splitlines()[0] if str(e).strip()
                          else type(e).__name__}
    else:
        importance = {"error": f"{len(complete)} completed trials: importance needs two"}
    write_json_atomic(os.path.join(job["out"], "importance.json"), importance)


def run(job):
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    # fail_stale_trials, which Optuna itself calls with heartbeats on, is marked experimental.
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    storage = open_storage(job["storage"], job["heartbeat_s"])
    try:
        study = open_study(job, storage)
    except StudyError:
        raise
    except Exception as e:
        raise StudyError(f"--storage {masked(job['storage'])}: {str(e).strip()}") from None
    if budget_left(study, job["trials"]) > 0:
        job = dict(job, baselines=baselines(job, study))
    fails = 0
    while budget_left(study, job["trials"]) > 0:
        states = []
        try:
            study.optimize(lambda trial: objective(job, trial), n_trials=1,
                           catch=(_core.ConfigError,), gc_after_trial=False,
                           callbacks=[lambda _, trial: states.append(trial.state)])
        except OverBudget:
            break
        fails = fails + 1 if states == [optuna.trial.TrialState.FAIL] else 0
        if fails >= _MAX_FAILS_IN_A_ROW:
            print(f"error: {fails} trials in a row failed (see their messages above)",
                  file=sys.stderr)
            write_record(job, study)
            return 1
    write_record(job, study)
    return 0


def main(argv):
    if len(argv) != 2:
        print("usage: python3 -m gaitlab.tune JOB_JSON (gaitlab tune writes it)", file=sys.stderr)
        return 2
    try:
        return run(json.loads(argv[1]))
    except StudyError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: the trial in progress is marked failed; run the same command to go "
              "on", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
