#pragma once
/// Every hyper-parameter of the DQN learner: the experiment file's `dqn` section. Each field's key,
/// unit, range and doc line are its Describe line (base/fields.h); the defaults are those a probe
/// of this design trained reliably with on the gait task. The checkpoint stores the config in
/// Describe's order (agent/checkpoint.cpp).

#include <cstdint>
#include <string>
#include <vector>

#include "base/fields.h"

namespace agent {

struct DqnConfig {
  // Network and optimiser
  /// Empty is a linear Q.
  std::vector<int> hidden{64, 64};
  double lr{1e-3};
  double adam_beta1{0.9};
  double adam_beta2{0.999};
  double adam_epsilon{1e-8};
  double max_grad_norm{10.0};
  /// `constant`: lr throughout; `linear` and `cosine` move from lr to lr_end over
  /// lr_decay_steps environment steps, then stay at lr_end.
  std::string lr_schedule{"constant"};
  double lr_end{1e-4};
  std::int64_t lr_decay_steps{100000};

  // TD target and loss
  double gamma{0.97};
  /// In units of Q (reward): quadratic for |TD error| < δ.
  double huber_delta{1.0};
  bool double_dqn{true};
  /// Rewards summed before bootstrapping: the target of step t is Σ_{i<k} γ^i r_{t+i} +
  /// γ^k max Q(s_{t+k}), k = n_step or the steps left in the episode (agent/n_step.h).
  int n_step{1};

  // Replay and update cadence
  int replay_capacity{100000};
  int batch_size{64};
  std::int64_t learning_starts{2000};
  int train_every{1};
  int gradient_steps{1};

  // Target network
  /// `polyak`: θ' ← (1 − τ)θ' + τθ after every learning step; `hard`: θ' ← θ every
  /// target_sync_every learning steps.
  std::string target_update{"polyak"};
  double tau{0.005};
  std::int64_t target_sync_every{1000};

  // The greedy policy
  /// > 0: an average of the online network acts greedily (ActGreedy: evaluations, policy.ckpt),
  /// θ̄ ← (1 − average_tau)θ̄ + average_tau·θ after every learning step; exploration keeps acting
  /// on the online network. 0: the online network acts greedily too.
  double average_tau{0.0};

  // Exploration (ε-greedy over environment steps)
  double epsilon_start{1.0};
  double epsilon_end{0.05};
  std::int64_t epsilon_decay_steps{100000};
  /// `exponential` is geometric between the same endpoints.
  std::string epsilon_decay{"linear"};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("hidden", hidden, "1", Range::Closed(1, 4096), "hidden layer widths, input → output",
            base::Count{0, 8});
    v.Field("lr", lr, "1", Range::LeftOpen(0, 1), "Adam step size");
    v.Field("adam_beta1", adam_beta1, "1", Range::RightOpen(0, 1), "Adam first-moment decay");
    v.Field("adam_beta2", adam_beta2, "1", Range::RightOpen(0, 1), "Adam second-moment decay");
    v.Field("adam_epsilon", adam_epsilon, "1", Range::LeftOpen(0, 1), "Adam's ε added to sqrt(v̂)");
    v.Field("max_grad_norm", max_grad_norm, "1", Range::Closed(0, 1e6),
            "clip the gradient's L2 norm to this (0 = off)");
    v.Choice("lr_schedule", lr_schedule, {"constant", "linear", "cosine"},
             "learning-rate schedule over environment steps: constant, or linear/cosine to lr_end");
    v.Field("lr_end", lr_end, "1", Range::LeftOpen(0, 1),
            "learning rate from lr_decay_steps on (linear and cosine schedules)");
    v.Field("lr_decay_steps", lr_decay_steps, "1", Range::Closed(1, 1e12),
            "environment steps from lr to lr_end");
    v.Field("gamma", gamma, "1", Range::Closed(0, 1), "discount per step");
    v.Field("huber_delta", huber_delta, "1", Range::LeftOpen(0, 1e6), "Huber loss threshold δ");
    v.Flag("double_dqn", double_dqn,
           "Double DQN: the online network picks the next action, the target network scores it");
    v.Field("n_step", n_step, "1", Range::Closed(1, 100),
            "rewards summed before bootstrapping (1: one-step TD targets)");
    v.Field("replay_capacity", replay_capacity, "1", Range::Closed(1, 1e8),
            "replay memory capacity, transitions");
    v.Field("batch_size", batch_size, "1", Range::Closed(1, 65536),
            "transitions per learning step");
    v.Field("learning_starts", learning_starts, "1", Range::Closed(0, 1e12),
            "environment steps before the first learning step");
    v.Field("train_every", train_every, "1", Range::Closed(1, 1e6),
            "learn every this many environment steps");
    v.Field("gradient_steps", gradient_steps, "1", Range::Closed(1, 1000),
            "learning steps each time learning is due");
    v.Choice("target_update", target_update, {"polyak", "hard"},
             "polyak: soft update after every learning step; hard: copy every target_sync_every");
    v.Field("tau", tau, "1", Range::LeftOpen(0, 1), "Polyak averaging rate");
    v.Field("target_sync_every", target_sync_every, "1", Range::Closed(1, 1e9),
            "hard-sync interval, learning steps");
    v.Field("average_tau", average_tau, "1", Range::Closed(0, 1),
            "rate of the weight average that acts greedily (0: the online network acts)");
    v.Field("epsilon_start", epsilon_start, "1", Range::Closed(0, 1), "exploration rate at step 0");
    v.Field("epsilon_end", epsilon_end, "1", Range::Closed(0, 1),
            "exploration rate from epsilon_decay_steps on");
    v.Field("epsilon_decay_steps", epsilon_decay_steps, "1", Range::Closed(0, 1e12),
            "environment steps from epsilon_start to epsilon_end");
    v.Choice("epsilon_decay", epsilon_decay, {"linear", "exponential"},
             "shape of the exploration schedule");
  }
  /// The replay memory holds a batch; exponential decay needs ε > 0. @throws base::RuleBroken.
  void Validate() const;

  bool operator==(const DqnConfig&) const = default;
};

}  // namespace agent
