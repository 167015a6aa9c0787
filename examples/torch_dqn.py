#!/usr/bin/env python3
"""Double DQN in PyTorch on gaitlab.Env: an independent learner on the same environment.

    PYTHONPATH=build/python python3 examples/torch_dqn.py experiments/quickstart.yaml --seed 1

This is the cross-check of gaitlab's C++ learner (agent/dqn.cpp, app/lab/trainer.cpp), CleanRL style:
one file, top to bottom. Every hyperparameter is the experiment's (its `dqn` and `train` keys,
printed below as one table and written into log.txt), and the protocol is the C++ trainer's: an
attempt is one gait cycle tried from the home posture, a timeout or a completed cycle is a
truncation (bootstrap) and any other failure terminal, "converged" is the first attempt after which
train.converge_window attempts in a row complete, and a greedy evaluation every
train.eval_every_attempts keeps the best policy. The evaluation and the run folder are gaitlab's
own (Env.evaluate, Env.write_run): runs/<name>_torch/ holds config.yaml, log.txt, train.csv,
eval.csv, gait.csv, summary.json, figures/ and policy.pt (the best network, a torch state dict),
so `gaitlab compare runs/quickstart runs/quickstart_torch --by name` tables the two learners.
"""

import argparse
import csv
import io
import json
import math
import os
import pathlib
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

import gaitlab

# The experiment keys this learner reads: the hyperparameter table.
HYPERPARAMETERS = [
    "seed", "dqn.hidden", "dqn.lr", "dqn.adam_beta1", "dqn.adam_beta2", "dqn.adam_epsilon",
    "dqn.max_grad_norm", "dqn.gamma", "dqn.huber_delta", "dqn.double_dqn", "dqn.replay_capacity",
    "dqn.batch_size", "dqn.learning_starts", "dqn.train_every", "dqn.gradient_steps",
    "dqn.target_update", "dqn.tau", "dqn.target_sync_every", "dqn.epsilon_start",
    "dqn.epsilon_end", "dqn.epsilon_decay_steps", "dqn.epsilon_decay", "train.max_attempts",
    "train.max_steps", "train.max_wall_s", "train.converge_window", "train.stop_when_solved",
    "train.eval_every_attempts", "train.eval_cycles", "train.checkpoint_every_attempts",
    "eval.cycles",
]
FAIL_CAUSES = ["completed", "interference", "too_far", "ramp", "timeout"]


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("experiment", nargs="?", default="experiments/quickstart.yaml")
    p.add_argument("--seed", type=int, help="override the experiment's seed")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override an experiment key, as gaitlab run --set (repeatable)")
    p.add_argument("--out", default="runs", help="parent folder of the run folder")
    p.add_argument("--name", help="run name and folder (default: the experiment's name + _torch)")
    p.add_argument("--init-from", metavar="RUN_DIR",
                   help="start from a C++ run's policy.ckpt (fine-tuning; same dqn.hidden)")
    p.add_argument("--threads", type=int, default=1,
                   help="torch threads (a 64-64 MLP on batches of 64 is fastest on one)")
    p.add_argument("--no-figures", action="store_true", help="skip the figures and the video")
    return p.parse_args()


class QNetwork(nn.Module):
    """ReLU hidden layers, a linear output, He-normal weights and zero biases (as agent::Mlp)."""

    def __init__(self, state_dim, hidden, num_actions):
        super().__init__()
        sizes = [state_dim] + list(hidden) + [num_actions]
        layers = []
        for k, (fan_in, fan_out) in enumerate(zip(sizes[:-1], sizes[1:])):
            linear = nn.Linear(fan_in, fan_out)
            nn.init.kaiming_normal_(linear.weight, nonlinearity="relu")
            nn.init.zeros_(linear.bias)
            layers.append(linear)
            if k + 2 < len(sizes):
                layers.append(nn.ReLU())
        self.network = nn.Sequential(*layers)

    def forward(self, x):
        return self.network(x)


class ReplayBuffer:
    """The last `capacity` transitions, sampled uniformly with replacement (agent::ReplayMemory)."""

    def __init__(self, capacity, state_dim):
        self.s = np.zeros((capacity, state_dim), np.float32)
        self.a = np.zeros(capacity, np.int64)
        self.r = np.zeros(capacity, np.float32)
        self.s_next = np.zeros((capacity, state_dim), np.float32)
        self.terminal = np.zeros(capacity, np.float32)
        self.capacity, self.size, self.head = capacity, 0, 0

    def push(self, s, a, r, s_next, terminal):
        i = self.head
        self.s[i], self.a[i], self.r[i], self.s_next[i], self.terminal[i] = s, a, r, s_next, terminal
        self.head = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, rng, batch):
        i = rng.integers(self.size, size=batch)
        return tuple(torch.from_numpy(x[i]) for x in (self.s, self.a, self.r, self.s_next,
                                                      self.terminal))


def epsilon_at(step, start, end, decay_steps, shape):
    if step >= decay_steps:
        return end
    fraction = step / decay_steps
    return start * (end / start) ** fraction if shape == "exponential" \
        else start + (end - start) * fraction


def greedy(net):
    def act(obs):
        with torch.no_grad():
            return int(net(torch.from_numpy(obs)).argmax())
    return act


def write_atomic(path, text):
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def main():
    args = parse_args()
    torch.set_num_threads(args.threads)
    sets = list(args.set) + ([f"seed={args.seed}"] if args.seed is not None else [])
    experiment = gaitlab.Env(args.experiment, overrides=sets)
    name = args.name or experiment.name + "_torch"
    description = experiment.description or experiment.name
    env = gaitlab.Env(args.experiment, overrides=sets + [
        f"name={name}", f"description={json.dumps(description + ' (examples/torch_dqn.py)')}"])
    c = env.config
    out_dir = pathlib.Path(args.out) / name
    out_dir.mkdir(parents=True, exist_ok=True)
    log = open(out_dir / "log.txt", "a")

    def say(message):
        line = f"[{time.strftime('%Y-%m-%d %H:%M:%S')}] {message}"
        print(line, flush=True)
        log.write(line + "\n")
        log.flush()

    say(f"torch_dqn {name} -> {out_dir} (torch {torch.__version__}, gaitlab "
        f"{gaitlab.__version__}, {args.threads} thread(s))")
    say("hyperparameters:\n" + "\n".join(f"  {k:32} {c[k]}" for k in HYPERPARAMETERS) +
        (f"\n  {'init_from':32} {args.init_from}" if args.init_from else ""))

    # Seeding: the learner's draws from the learner's seed stream, the env's as the C++ trainer's
    seed = c["seed"]
    torch.manual_seed(gaitlab.derive_seed(seed, 1))
    rng = np.random.default_rng(gaitlab.derive_seed(seed, 1))

    q = QNetwork(env.state_size, c["dqn.hidden"], env.num_actions)
    if args.init_from:
        linears = [m for m in q.network if isinstance(m, nn.Linear)]
        for linear, (w, b) in zip(linears, gaitlab.Policy(args.init_from).layers(), strict=True):
            linear.weight.data.copy_(torch.from_numpy(w))
            linear.bias.data.copy_(torch.from_numpy(b))
    target = QNetwork(env.state_size, c["dqn.hidden"], env.num_actions)
    target.load_state_dict(q.state_dict())
    optimizer = torch.optim.Adam(q.parameters(), lr=c["dqn.lr"],
                                 betas=(c["dqn.adam_beta1"], c["dqn.adam_beta2"]),
                                 eps=c["dqn.adam_epsilon"])
    replay = ReplayBuffer(c["dqn.replay_capacity"], env.state_size)

    best = {"completion": -1.0, "rms_mm": math.inf, "state": None}

    def evaluate_and_keep_best():
        m = env.evaluate(greedy(q), cycles=c["train.eval_cycles"])
        if m["completion_rate"] > best["completion"] or (
                m["completion_rate"] == best["completion"] and m["tracking_rms_mm"] < best["rms_mm"]):
            best.update(completion=m["completion_rate"], rms_mm=m["tracking_rms_mm"],
                        state={k: v.clone() for k, v in q.state_dict().items()})
            torch.save(best["state"], out_dir / "policy.pt")
        return m

    rows, streak, converged_at, total_steps, updates = [], 0, None, 0, 0
    fail_causes = dict.fromkeys(FAIL_CAUSES, 0)
    last_eval = math.nan
    start = time.perf_counter()
    attempt = 0
    while (attempt < c["train.max_attempts"] and total_steps < c["train.max_steps"]
           and (c["train.max_wall_s"] <= 0 or time.perf_counter() - start < c["train.max_wall_s"])):
        # A fresh env every checkpoint interval, seeded as app/lab/trainer.cpp seeds its own
        interval = c["train.checkpoint_every_attempts"]
        env_seed = gaitlab.derive_seed(seed, 100 + attempt // interval) \
            if attempt % interval == 0 else None
        obs, _ = env.reset(seed=env_seed)
        attempt += 1
        row = {"attempt": attempt, "steps": 0, "points_reached": 0, "return": 0.0}
        loss_sum, loss_count = 0.0, 0
        while True:
            # Act
            epsilon = epsilon_at(total_steps, c["dqn.epsilon_start"], c["dqn.epsilon_end"],
                                 c["dqn.epsilon_decay_steps"], c["dqn.epsilon_decay"])
            if rng.random() < epsilon:
                action = int(rng.integers(env.num_actions))
            else:
                action = greedy(q)(obs)
            # Step
            next_obs, reward, terminated, truncated, info = env.step(action)
            # Store transition (a timeout or a completed cycle is a truncation: bootstrap)
            replay.push(obs, action, reward, next_obs, terminated)
            total_steps += 1
            # Learn
            if (total_steps >= c["dqn.learning_starts"] and replay.size >= c["dqn.batch_size"]
                    and total_steps % c["dqn.train_every"] == 0):
                for _ in range(c["dqn.gradient_steps"]):
                    s, a, r, s_next, term = replay.sample(rng, c["dqn.batch_size"])
                    with torch.no_grad():
                        q_next = target(s_next)
                        a_star = (q(s_next) if c["dqn.double_dqn"] else q_next).argmax(1, True)
                        td_target = r + c["dqn.gamma"] * (1 - term) * q_next.gather(1, a_star)[:, 0]
                    q_sa = q(s).gather(1, a[:, None])[:, 0]
                    loss = F.huber_loss(q_sa, td_target, delta=c["dqn.huber_delta"])
                    optimizer.zero_grad()
                    loss.backward()
                    if c["dqn.max_grad_norm"] > 0:
                        nn.utils.clip_grad_norm_(q.parameters(), c["dqn.max_grad_norm"])
                    optimizer.step()
                    updates += 1
                    # Target network
                    if c["dqn.target_update"] == "polyak":
                        with torch.no_grad():
                            for p, p_target in zip(q.parameters(), target.parameters()):
                                p_target.lerp_(p, c["dqn.tau"])
                    elif updates % c["dqn.target_sync_every"] == 0:
                        target.load_state_dict(q.state_dict())
                    loss_sum += loss.item()
                    loss_count += 1
            row["steps"] += 1
            row["return"] += reward
            for term in (k for k in info if k.startswith("reward_")):  # the reward's terms
                row[term] = row.get(term, 0.0) + info[term]
            row["points_reached"] += int(info["reached"])
            obs = next_obs
            if terminated or truncated:
                cause = "completed" if info["cycle_completed"] else info["fail_cause"]
                fail_causes[cause] += 1
                row.update(completed=int(info["cycle_completed"]), fail_cause=info["fail_cause"])
                break

        # Attempt accounting
        streak = streak + 1 if row["completed"] else 0
        if converged_at is None and streak >= c["train.converge_window"]:
            converged_at = attempt - c["train.converge_window"]
            say(f"converged: {c['train.converge_window']} attempts in a row completed after "
                f"attempt {converged_at}")
        epsilon = epsilon_at(total_steps, c["dqn.epsilon_start"], c["dqn.epsilon_end"],
                             c["dqn.epsilon_decay_steps"], c["dqn.epsilon_decay"])
        row.update(total_steps=total_steps, points_per_cycle=env.points_per_cycle, epsilon=epsilon, loss=loss_sum / loss_count if loss_count else math.nan,
                   eval_completion=math.nan, eval_rms_mm=math.nan)
        # Greedy evaluation keeps the best policy
        if c["train.eval_every_attempts"] > 0 and attempt % c["train.eval_every_attempts"] == 0:
            m = evaluate_and_keep_best()
            last_eval = row["eval_completion"] = m["completion_rate"]
            row["eval_rms_mm"] = m["tracking_rms_mm"]
            window = rows[-c["train.converge_window"] + 1:] + [row]
            say(f"attempt {attempt}: {total_steps} steps, completion "
                f"{np.mean([r['completed'] for r in window]):.2f}, eps {epsilon:.3f}, "
                f"{total_steps / (time.perf_counter() - start):.0f} steps/s, "
                f"eval {last_eval:.2f}, best eval {best['completion']:.2f}")
        row["wall_s"] = time.perf_counter() - start
        rows.append(row)
        if c["train.stop_when_solved"] and converged_at is not None and last_eval == 1.0:
            break

    # The last policy competes with the best one seen
    evaluate_and_keep_best()
    wall_s = time.perf_counter() - start
    say(f"trained {attempt} attempts, {total_steps} steps in {wall_s:.1f} s "
        f"({total_steps / wall_s:.0f} steps/s); converged after "
        f"{converged_at if converged_at is not None else 'never'}")

    # The run folder: train.csv, then gaitlab's final evaluation of the best policy
    columns = ["attempt", "steps", "total_steps", "points_reached", "points_per_cycle",
               "completed", "fail_cause", "return", "epsilon", "loss", "wall_s", "eval_completion",
               "eval_rms_mm"]
    columns += [k for k in (rows[0] if rows else {}) if k.startswith("reward_")]
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(columns)
    for r in rows:
        writer.writerow([f"{r[k]:.9g}" if isinstance(r[k], float) else r[k] for k in columns])
    write_atomic(out_dir / "train.csv", text.getvalue())
    q.load_state_dict(best["state"])
    training = {"cycles_to_converge": converged_at, "train_cycles": attempt,
                "train_steps": total_steps, "train_wall_s": wall_s,
                "train_steps_per_s": total_steps / wall_s, "fail_causes": fail_causes,
                "learner": "examples/torch_dqn.py", "torch_version": torch.__version__}
    m = env.write_run(out_dir, greedy(q), training=training, figures=not args.no_figures)
    say(f"evaluation over {m['eval_cycles']} cycles: completion {m['completion_rate']:.3f}, tracking "
        f"rms {m['tracking_rms_mm']:.3f} mm, max {m['tracking_max_mm']:.3f} mm, torque "
        f"difference {m['torque_diff_nm']:.3f} N·m")
    print(out_dir / "summary.json")


if __name__ == "__main__":
    main()
