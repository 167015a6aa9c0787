#pragma once
/// A fixed-capacity ring of transitions (s, a, r, s', done, γ_k) with uniform sampling: r is the
/// (n-step) return and γ_k the discount of the bootstrap from s' (agent/n_step.h).

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace agent {

/// The largest replay memory a learner allocates, bytes: beyond it a config is refused rather than
/// failing in the allocator (dqn.replay_capacity is checked against it with the state's size).
inline constexpr std::uint64_t kMaxReplayBytes = std::uint64_t{4} << 30;

class ReplayMemory {
 public:
  /// Bytes one transition takes: two states of floats, an action, a reward, a done flag and a
  /// discount.
  static constexpr std::uint64_t BytesPerTransition(int state_dim) {
    return 2 * sizeof(float) * static_cast<std::uint64_t>(state_dim) + sizeof(int) + sizeof(float) +
           sizeof(std::uint8_t) + sizeof(float);
  }

  using Matrix = Eigen::MatrixXf;

  /// Room for `capacity` transitions of `state_dim`-vectors (both > 0, asserted), allocated at the
  /// first Push or Allocate: a learner loaded only to act never holds the memory.
  ReplayMemory(int capacity, int state_dim);

  /// Allocates the storage now, if not yet (a restore writes into it).
  void Allocate();

  /// Stores a transition, overwriting the oldest once the memory is full. `discount` is γ^k of
  /// the bootstrap from s_next (γ for a one-step transition).
  void Push(std::span<const float> s, int action, float reward, std::span<const float> s_next,
            bool done, float discount);

  /// Draws `indices.size()` slots uniformly, with replacement, from the filled part (size() > 0).
  void SampleIndices(std::mt19937_64& rng, std::span<int> indices) const;

  /// Copies the transitions at `indices` into the batch: states and next states as columns of
  /// state_dim × batch matrices (already of that size: no allocation), actions, rewards, dones,
  /// discounts.
  void Gather(std::span<const int> indices, Matrix& s, std::span<int> action,
              std::span<float> reward, Matrix& s_next, std::span<float> done,
              std::span<float> discount) const;

  int capacity() const { return capacity_; }
  int state_dim() const { return state_dim_; }
  /// Transitions stored (at most capacity()).
  int size() const { return size_; }
  /// The slot the next Push writes to.
  int head() const { return head_; }
  /// Transitions pushed since construction (or restore), overwritten ones included.
  std::int64_t pushes() const { return pushes_; }

  /// Slot access (0 ≤ slot < size()), for tests and the checkpoint.
  Eigen::Map<const Eigen::VectorXf> state(int slot) const;
  Eigen::Map<const Eigen::VectorXf> next_state(int slot) const;
  int action(int slot) const { return actions_[slot]; }
  float reward(int slot) const { return rewards_[slot]; }
  bool done(int slot) const { return dones_[slot] != 0; }
  float discount(int slot) const { return discounts_[slot]; }

  /// Raw storage for the checkpoint: the first size() columns/entries are meaningful (empty until
  /// allocated).
  const Matrix& states() const { return states_; }
  const Matrix& next_states() const { return next_states_; }
  const std::vector<int>& actions() const { return actions_; }
  const std::vector<float>& rewards() const { return rewards_; }
  const std::vector<std::uint8_t>& dones() const { return dones_; }
  const std::vector<float>& discounts() const { return discounts_; }
  Matrix& mutable_states() { return states_; }
  Matrix& mutable_next_states() { return next_states_; }
  std::vector<int>& mutable_actions() { return actions_; }
  std::vector<float>& mutable_rewards() { return rewards_; }
  std::vector<std::uint8_t>& mutable_dones() { return dones_; }
  std::vector<float>& mutable_discounts() { return discounts_; }
  /// Sets the ring's fill and write position after the storage was restored.
  void SetCursor(int size, int head, std::int64_t pushes);
  /// Empties the memory (keeps the allocation).
  void Clear() { SetCursor(0, 0, 0); }

 private:
  int capacity_;
  int state_dim_;
  Matrix states_;       // state_dim × capacity
  Matrix next_states_;  // state_dim × capacity
  std::vector<int> actions_;
  std::vector<float> rewards_;
  std::vector<std::uint8_t> dones_;
  std::vector<float> discounts_;
  int size_ = 0;
  int head_ = 0;
  std::int64_t pushes_ = 0;
};

}  // namespace agent
