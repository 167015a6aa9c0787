#pragma once
/// n-step returns: the last steps of an episode held back until n rewards are known, then stored as
/// one transition (s_t, a_t, R, s_{t+k}, done, γ^k) with R = Σ_{i<k} γ^i r_{t+i} and k = n, or
/// fewer at the end of an episode. The TD target of such a transition is R + γ^k (1 − done) max
/// Q(s_{t+k}, ·).
///
/// An episode ends in two ways, and both flush every step still held:
///   - terminal (the MDP ended): done = 1, nothing is bootstrapped;
///   - truncated (a time limit, or the caller stops a chain that could go on): done = 0, every
///     held step bootstraps from the state the last step returned, discounted by γ^(steps to it).

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace agent {

/// One transition ready for the replay memory.
struct NStepTransition {
  std::span<const float> s;
  int action = 0;
  float reward = 0.0f;  ///< Σ_{i<k} γ^i r_{t+i}
  std::span<const float> s_next;
  bool terminal = false;
  float discount = 0.0f;  ///< γ^k, the bootstrap's discount
};

class NStepAccumulator {
 public:
  /// Returns over `n` ≥ 1 steps (1: each step is stored as it comes) with discount γ ∈ [0, 1], of
  /// states of `state_dim` floats (both asserted).
  NStepAccumulator(int n, double gamma, int state_dim);

  /// Adds step (s, a, r, s_next) of the current episode and calls `emit(const NStepTransition&)`
  /// for each transition it completes, oldest first: the oldest held step once n are held, or at
  /// an episode's end (`terminal` or `truncated`) every held step. The spans passed to `emit` are
  /// valid during the call only.
  template <class Emit>
  void Add(std::span<const float> s, int action, float reward, std::span<const float> s_next,
           bool terminal, bool truncated, Emit&& emit) {
    Hold(s, action, reward);
    if (terminal || truncated) {
      while (held_ > 0) emit(Take(s_next, terminal));
    } else {
      last_next_.assign(s_next.begin(), s_next.end());
      if (held_ == n_) emit(Take(last_next_, false));
    }
  }

  /// Ends the episode as truncated after the last step added: every held step is emitted,
  /// bootstrapping from the state that step returned (as Add with `truncated` would have).
  template <class Emit>
  void Truncate(Emit&& emit) {
    while (held_ > 0) emit(Take(last_next_, false));
  }

  int n() const { return n_; }
  /// Steps held back (0 ≤ held() < n between calls).
  int held() const { return held_; }
  /// γ^k as float, k = 0 … n.
  float discount(int k) const { return discounts_[k]; }

  /// The held steps, oldest first, for the checkpoint: states (held × state_dim, step after step),
  /// actions, rewards, and the state the last of them returned (empty when none is held).
  std::vector<float> held_states() const;
  std::vector<int> held_actions() const;
  std::vector<float> held_rewards() const;
  std::vector<float> held_next() const;
  /// Replaces the held steps by these (as the accessors give them; fewer than n, asserted).
  void Restore(std::span<const float> states, std::span<const int> actions,
               std::span<const float> rewards, std::span<const float> next);

 private:
  void Hold(std::span<const float> s, int action, float reward);
  // The transition of the oldest held step, bootstrapping from `s_next`; drops that step.
  NStepTransition Take(std::span<const float> s_next, bool terminal);
  int Slot(int age) const { return (first_ + age) % n_; }

  int n_;
  int state_dim_;
  std::vector<double> gamma_powers_;  // γ^k, k = 0 … n, by repeated products (γ^1 is γ exactly)
  std::vector<float> discounts_;      // the same as float
  Eigen::MatrixXf states_;            // state_dim × n ring
  std::vector<int> actions_;
  std::vector<float> rewards_;
  std::vector<float> last_next_;  // the state the last step added returned, while steps are held
  int first_ = 0;                 // slot of the oldest held step
  int held_ = 0;
};

}  // namespace agent
