#include "agent/n_step.h"

#include "base/demand.h"

namespace agent {

NStepAccumulator::NStepAccumulator(int n, double gamma, int state_dim)
    : n_(n),
      state_dim_(state_dim),
      gamma_powers_(n + 1, 1.0),
      discounts_(n + 1, 1.0f),
      states_(state_dim, n),
      actions_(n, 0),
      rewards_(n, 0.0f),
      last_next_(state_dim, 0.0f) {
  GAITLAB_DEMAND(n >= 1 && gamma >= 0 && gamma <= 1 && state_dim > 0);
  for (int k = 1; k <= n; ++k) {
    gamma_powers_[k] = gamma_powers_[k - 1] * gamma;
    discounts_[k] = static_cast<float>(gamma_powers_[k]);
  }
}

void NStepAccumulator::Hold(std::span<const float> s, int action, float reward) {
  GAITLAB_DEMAND(static_cast<int>(s.size()) == state_dim_ && held_ < n_);
  const int slot = Slot(held_);
  states_.col(slot) = Eigen::Map<const Eigen::VectorXf>(s.data(), state_dim_);
  actions_[slot] = action;
  rewards_[slot] = reward;
  ++held_;
}

NStepTransition NStepAccumulator::Take(std::span<const float> s_next, bool terminal) {
  GAITLAB_DEMAND(held_ > 0 && static_cast<int>(s_next.size()) == state_dim_);
  // The sum in double: one rounding to float, so a 1-step return is the reward exactly.
  double sum = 0.0;
  for (int i = 0; i < held_; ++i) sum += gamma_powers_[i] * rewards_[Slot(i)];
  NStepTransition t;
  t.s = {states_.col(first_).data(), static_cast<std::size_t>(state_dim_)};
  t.action = actions_[first_];
  t.reward = static_cast<float>(sum);
  t.s_next = s_next;
  t.terminal = terminal;
  t.discount = discounts_[held_];
  // The slot's data stays in place until the next Hold, after `emit` has used it.
  first_ = (first_ + 1) % n_;
  --held_;
  return t;
}

std::vector<float> NStepAccumulator::held_states() const {
  std::vector<float> out;
  out.reserve(static_cast<std::size_t>(held_) * state_dim_);
  for (int i = 0; i < held_; ++i) {
    const float* col = states_.col(Slot(i)).data();
    out.insert(out.end(), col, col + state_dim_);
  }
  return out;
}

std::vector<int> NStepAccumulator::held_actions() const {
  std::vector<int> out;
  for (int i = 0; i < held_; ++i) out.push_back(actions_[Slot(i)]);
  return out;
}

std::vector<float> NStepAccumulator::held_rewards() const {
  std::vector<float> out;
  for (int i = 0; i < held_; ++i) out.push_back(rewards_[Slot(i)]);
  return out;
}

std::vector<float> NStepAccumulator::held_next() const {
  return held_ > 0 ? last_next_ : std::vector<float>{};
}

void NStepAccumulator::Restore(std::span<const float> states, std::span<const int> actions,
                               std::span<const float> rewards, std::span<const float> next) {
  const auto held = static_cast<int>(actions.size());
  GAITLAB_DEMAND(held < n_ && rewards.size() == actions.size() &&
                 states.size() == actions.size() * static_cast<std::size_t>(state_dim_) &&
                 next.size() == (held > 0 ? static_cast<std::size_t>(state_dim_) : 0));
  if (!next.empty()) last_next_.assign(next.begin(), next.end());
  first_ = 0;
  held_ = 0;
  for (int i = 0; i < held; ++i) {
    Hold(states.subspan(static_cast<std::size_t>(i) * state_dim_, state_dim_), actions[i],
         rewards[i]);
  }
}

}  // namespace agent
