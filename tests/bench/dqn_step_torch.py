#!/usr/bin/python3
"""The PyTorch peer of agent_bench's BM_LearnStep: one Double-DQN learning step, one thread.

The same step as agent::Dqn::Learn with the defaults of agent::DqnConfig: a ReLU MLP
state_dim-H-H-actions (He init), a batch drawn uniformly from a filled replay memory, the target
y = r + gamma (1 - done) Q_target(s', argmax_a Q_online(s', a)), the Huber loss (delta 1) of
Q_online(s, a) - y averaged over the batch, the gradient clipped to norm 10, Adam (lr 1e-3), and a
Polyak target update (tau 0.005). Each step also stores one transition, as BM_LearnStep does.

    /usr/bin/python3 tests/bench/dqn_step_torch.py --hidden 64 --actions 27

Prints one JSON object: the net, updates_per_s (median over --repetitions), its min and max, and
the CPU time per update. Needs Debian's python3-torch (an optional dependency of this benchmark
only).
"""

import argparse
import json
import statistics
import time

import torch
from torch import nn
from torch.nn import functional as F


def make_net(state_dim, hidden, actions):
    layers, width = [], state_dim
    for h in hidden:
        layers += [nn.Linear(width, h), nn.ReLU()]
        width = h
    layers.append(nn.Linear(width, actions))
    net = nn.Sequential(*layers)
    for m in net:
        if isinstance(m, nn.Linear):
            nn.init.kaiming_normal_(m.weight, nonlinearity="relu")
            nn.init.zeros_(m.bias)
    return net


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--state-dim", type=int, default=5)
    p.add_argument("--hidden", type=int, default=64, help="width of both hidden layers")
    p.add_argument("--actions", type=int, default=27)
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--replay", type=int, default=10000, help="transitions in the memory")
    p.add_argument("--steps", type=int, default=1000, help="learning steps per repetition")
    p.add_argument("--repetitions", type=int, default=5)
    args = p.parse_args()

    torch.set_num_threads(1)
    torch.manual_seed(1)
    gamma, tau, huber_delta, max_grad_norm = 0.97, 0.005, 1.0, 10.0
    online = make_net(args.state_dim, [args.hidden] * 2, args.actions)
    target = make_net(args.state_dim, [args.hidden] * 2, args.actions)
    target.load_state_dict(online.state_dict())
    for q in target.parameters():
        q.requires_grad_(False)
    adam = torch.optim.Adam(online.parameters(), lr=1e-3, betas=(0.9, 0.999), eps=1e-8)

    # A ring of transitions, filled before timing.
    n, dim = args.replay, args.state_dim
    states, next_states = torch.randn(n, dim), torch.randn(n, dim)
    actions = torch.randint(0, args.actions, (n,))
    rewards, dones = torch.randn(n), torch.zeros(n)
    head = 0
    new_s, new_s_next = torch.randn(dim), torch.randn(dim)

    def step():
        nonlocal head
        states[head], next_states[head] = new_s, new_s_next
        actions[head], rewards[head], dones[head] = 1, 0.5, 0.0
        head = (head + 1) % n
        idx = torch.randint(0, n, (args.batch,))
        s, s_next = states[idx], next_states[idx]
        a, r, d = actions[idx], rewards[idx], dones[idx]
        with torch.no_grad():
            a_star = online(s_next).argmax(dim=1, keepdim=True)
            q_next = target(s_next).gather(1, a_star).squeeze(1)
            y = r + gamma * (1.0 - d) * q_next
        q = online(s).gather(1, a.unsqueeze(1)).squeeze(1)
        loss = F.huber_loss(q, y, delta=huber_delta)
        adam.zero_grad(set_to_none=True)
        loss.backward()
        nn.utils.clip_grad_norm_(online.parameters(), max_grad_norm)
        adam.step()
        with torch.no_grad():
            for pt, po in zip(target.parameters(), online.parameters()):
                pt.lerp_(po, tau)
        return loss

    for _ in range(200):  # warm-up: allocator, Adam's state
        step()
    rates, cpu_us = [], []
    for _ in range(args.repetitions):
        cpu0 = time.process_time()  # CPU time, as agent_bench reports
        for _ in range(args.steps):
            step()
        cpu = time.process_time() - cpu0
        rates.append(args.steps / cpu)
        cpu_us.append(cpu / args.steps * 1e6)
    net = f"{args.state_dim}-{args.hidden}-{args.hidden}-{args.actions}"
    print(json.dumps({"net": net, "batch": args.batch, "torch": torch.__version__,
                      "updates_per_s": statistics.median(rates), "min": min(rates),
                      "max": max(rates), "cpu_us_per_update": statistics.median(cpu_us)}))


if __name__ == "__main__":
    main()
