#include "agent/dqn_config.h"

#include <sstream>
#include <stdexcept>

namespace agent {
namespace {

constexpr int kMaxHiddenLayers = 8;
constexpr int kMaxHiddenWidth = 4096;
constexpr double kMaxGradNorm = 1e6;
constexpr double kMaxHuberDelta = 1e6;
constexpr int kMaxReplayCapacity = 100'000'000;
constexpr int kMaxBatchSize = 65536;
constexpr std::int64_t kMaxSteps = 1'000'000'000'000;
constexpr int kMaxTrainEvery = 1'000'000;
constexpr int kMaxGradientSteps = 1000;
constexpr std::int64_t kMaxTargetSyncEvery = 1'000'000'000;

template <typename T>
void Require(bool ok, const std::string& field, const T& value, const std::string& allowed) {
  if (ok) return;
  std::ostringstream msg;
  msg << "dqn." << field << " = " << value << " is out of range: expected " << allowed;
  throw std::invalid_argument(msg.str());
}

}  // namespace

void DqnConfig::Validate() const {
  Require(static_cast<int>(hidden.size()) <= kMaxHiddenLayers, "hidden", hidden.size(),
          "at most 8 layers");
  for (std::size_t i = 0; i < hidden.size(); ++i) {
    Require(hidden[i] >= 1 && hidden[i] <= kMaxHiddenWidth, "hidden[" + std::to_string(i) + "]",
            hidden[i], "[1, 4096]");
  }
  Require(lr > 0 && lr <= 1, "lr", lr, "(0, 1]");
  Require(adam_beta1 >= 0 && adam_beta1 < 1, "adam_beta1", adam_beta1, "[0, 1)");
  Require(adam_beta2 >= 0 && adam_beta2 < 1, "adam_beta2", adam_beta2, "[0, 1)");
  Require(adam_epsilon > 0 && adam_epsilon <= 1, "adam_epsilon", adam_epsilon, "(0, 1]");
  Require(max_grad_norm >= 0 && max_grad_norm <= kMaxGradNorm, "max_grad_norm", max_grad_norm,
          "[0, 1e6] (0 = off)");
  Require(gamma >= 0 && gamma <= 1, "gamma", gamma, "[0, 1]");
  Require(huber_delta > 0 && huber_delta <= kMaxHuberDelta, "huber_delta", huber_delta, "(0, 1e6]");
  Require(replay_capacity >= 1 && replay_capacity <= kMaxReplayCapacity, "replay_capacity",
          replay_capacity, "[1, 1e8] transitions");
  Require(batch_size >= 1 && batch_size <= kMaxBatchSize, "batch_size", batch_size, "[1, 65536]");
  Require(replay_capacity >= batch_size, "replay_capacity", replay_capacity,
          "at least dqn.batch_size (" + std::to_string(batch_size) + ")");
  Require(learning_starts >= 0 && learning_starts <= kMaxSteps, "learning_starts", learning_starts,
          "[0, 1e12] environment steps");
  Require(train_every >= 1 && train_every <= kMaxTrainEvery, "train_every", train_every,
          "[1, 1e6] environment steps");
  Require(gradient_steps >= 1 && gradient_steps <= kMaxGradientSteps, "gradient_steps",
          gradient_steps, "[1, 1000]");
  Require(target_update == "polyak" || target_update == "hard", "target_update", target_update,
          "polyak or hard");
  Require(tau > 0 && tau <= 1, "tau", tau, "(0, 1]");
  Require(target_sync_every >= 1 && target_sync_every <= kMaxTargetSyncEvery, "target_sync_every",
          target_sync_every, "[1, 1e9] learning steps");
  Require(epsilon_decay == "linear" || epsilon_decay == "exponential", "epsilon_decay",
          epsilon_decay, "linear or exponential");
  const bool exponential = epsilon_decay == "exponential";
  Require(epsilon_start >= 0 && epsilon_start <= 1 && (!exponential || epsilon_start > 0),
          "epsilon_start", epsilon_start, exponential ? "(0, 1] for exponential decay" : "[0, 1]");
  Require(epsilon_end >= 0 && epsilon_end <= 1 && (!exponential || epsilon_end > 0), "epsilon_end",
          epsilon_end, exponential ? "(0, 1] for exponential decay" : "[0, 1]");
  Require(epsilon_decay_steps >= 0 && epsilon_decay_steps <= kMaxSteps, "epsilon_decay_steps",
          epsilon_decay_steps, "[0, 1e12] environment steps");
}

}  // namespace agent
