#pragma once
/// Every hyper-parameter of the DQN learner (the experiment file's `dqn` section, key = field
/// name). The defaults are those a probe of this design trained reliably with on the gait task.

#include <cstdint>
#include <string>
#include <vector>

namespace agent {

struct DqnConfig {
  // Network and optimiser
  /// Hidden layer widths, input → output; empty is a linear Q. Each in [1, 4096], at most 8 layers.
  std::vector<int> hidden{64, 64};
  /// Adam step size, per update. Range (0, 1].
  double lr = 1e-3;
  /// Adam first-moment decay. Range [0, 1).
  double adam_beta1 = 0.9;
  /// Adam second-moment decay. Range [0, 1).
  double adam_beta2 = 0.999;
  /// Adam's ε added to sqrt(v̂). Range (0, 1].
  double adam_epsilon = 1e-8;
  /// Clip the gradient's L2 norm to this before each Adam step; 0 = off. Range [0, 1e6].
  double max_grad_norm = 10.0;

  // TD target and loss
  /// Discount per environment step. Range [0, 1].
  double gamma = 0.97;
  /// Huber loss threshold δ, in units of Q (reward). Quadratic for |TD error| < δ. Range (0, 1e6].
  double huber_delta = 1.0;
  /// Double DQN: the online network picks the next action, the target network scores it.
  bool double_dqn = true;

  // Replay and update cadence
  /// Replay memory capacity, transitions. Range [1, 1e8] and ≥ batch_size.
  int replay_capacity = 100000;
  /// Transitions per learning step. Range [1, 65536].
  int batch_size = 64;
  /// Environment steps before the first learning step (the warm-up). Range [0, 1e12].
  std::int64_t learning_starts = 2000;
  /// Learn every this many environment steps. Range [1, 1e6].
  int train_every = 1;
  /// Learning steps each time learning is due. Range [1, 1000].
  int gradient_steps = 1;

  // Target network
  /// `polyak`: θ' ← (1 − τ)θ' + τθ after every learning step; `hard`: θ' ← θ every
  /// target_sync_every learning steps.
  std::string target_update = "polyak";
  /// Polyak averaging rate per learning step. Range (0, 1].
  double tau = 0.005;
  /// Hard-sync interval, learning steps. Range [1, 1e9].
  std::int64_t target_sync_every = 1000;

  // Exploration (ε-greedy over environment steps)
  /// ε at step 0. Range [0, 1] (> 0 for `exponential`).
  double epsilon_start = 1.0;
  /// ε from epsilon_decay_steps on. Range [0, 1] (> 0 for `exponential`).
  double epsilon_end = 0.05;
  /// Environment steps from epsilon_start to epsilon_end. Range [0, 1e12].
  std::int64_t epsilon_decay_steps = 100000;
  /// `linear` or `exponential` (geometric between the same endpoints).
  std::string epsilon_decay = "linear";

  /// @throws std::invalid_argument naming `dqn.<field>` and its allowed range.
  void Validate() const;

  bool operator==(const DqnConfig&) const = default;
};

}  // namespace agent
