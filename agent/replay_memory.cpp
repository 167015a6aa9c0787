#include "agent/replay_memory.h"

#include "base/demand.h"

namespace agent {

ReplayMemory::ReplayMemory(int capacity, int state_dim)
    : capacity_(capacity), state_dim_(state_dim) {
  GAITLAB_DEMAND(capacity > 0 && state_dim > 0);
}

void ReplayMemory::Allocate() {
  if (states_.size() != 0) return;
  states_.setZero(state_dim_, capacity_);
  next_states_.setZero(state_dim_, capacity_);
  actions_.assign(capacity_, 0);
  rewards_.assign(capacity_, 0.0f);
  dones_.assign(capacity_, 0);
  discounts_.assign(capacity_, 0.0f);
}

void ReplayMemory::Push(std::span<const float> s, int action, float reward,
                        std::span<const float> s_next, bool done, float discount) {
  GAITLAB_DEMAND(static_cast<int>(s.size()) == state_dim_ &&
                 static_cast<int>(s_next.size()) == state_dim_);
  Allocate();
  states_.col(head_) = Eigen::Map<const Eigen::VectorXf>(s.data(), state_dim_);
  next_states_.col(head_) = Eigen::Map<const Eigen::VectorXf>(s_next.data(), state_dim_);
  actions_[head_] = action;
  rewards_[head_] = reward;
  dones_[head_] = done ? 1 : 0;
  discounts_[head_] = discount;
  head_ = (head_ + 1) % capacity_;
  if (size_ < capacity_) ++size_;
  ++pushes_;
}

void ReplayMemory::SampleIndices(std::mt19937_64& rng, std::span<int> indices) const {
  GAITLAB_DEMAND(size_ > 0);
  std::uniform_int_distribution<int> pick(0, size_ - 1);
  for (int& i : indices) i = pick(rng);
}

void ReplayMemory::Gather(std::span<const int> indices, Matrix& s, std::span<int> action,
                          std::span<float> reward, Matrix& s_next, std::span<float> done,
                          std::span<float> discount) const {
  const auto batch = static_cast<Eigen::Index>(indices.size());
  GAITLAB_DEMAND(s.rows() == state_dim_ && s.cols() == batch);
  GAITLAB_DEMAND(s_next.rows() == state_dim_ && s_next.cols() == batch);
  GAITLAB_DEMAND(action.size() == indices.size() && reward.size() == indices.size() &&
                 done.size() == indices.size() && discount.size() == indices.size());
  // A full memory (10⁵ transitions, 5 MB) lies beyond the core's cache, and each sample touches
  // six arrays: ask for all of those lines before reading any, so their misses overlap.
  for (const int i : indices) {
    GAITLAB_DEMAND(i >= 0 && i < size_);
    __builtin_prefetch(states_.col(i).data());
    __builtin_prefetch(next_states_.col(i).data());
    __builtin_prefetch(&actions_[i]);
    __builtin_prefetch(&rewards_[i]);
    __builtin_prefetch(&dones_[i]);
    __builtin_prefetch(&discounts_[i]);
  }
  for (Eigen::Index b = 0; b < batch; ++b) {
    const int i = indices[b];
    for (int d = 0; d < state_dim_; ++d) {  // a few values: a loop, not a call to memmove
      s(d, b) = states_(d, i);
      s_next(d, b) = next_states_(d, i);
    }
    action[b] = actions_[i];
    reward[b] = rewards_[i];
    done[b] = dones_[i] ? 1.0f : 0.0f;
    discount[b] = discounts_[i];
  }
}

Eigen::Map<const Eigen::VectorXf> ReplayMemory::state(int slot) const {
  GAITLAB_DEMAND(slot >= 0 && slot < size_);
  return {states_.col(slot).data(), state_dim_};
}

Eigen::Map<const Eigen::VectorXf> ReplayMemory::next_state(int slot) const {
  GAITLAB_DEMAND(slot >= 0 && slot < size_);
  return {next_states_.col(slot).data(), state_dim_};
}

void ReplayMemory::SetCursor(int size, int head, std::int64_t pushes) {
  GAITLAB_DEMAND(size >= 0 && size <= capacity_ && head >= 0 && head < capacity_ && pushes >= size);
  size_ = size;
  head_ = head;
  pushes_ = pushes;
}

}  // namespace agent
