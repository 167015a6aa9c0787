// The replay ring: overwrite order, capacity, contents and uniform sampling.

#include "agent/replay_memory.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace agent {
namespace {

void PushNumbered(ReplayMemory& memory, int n) {
  const std::vector<float> s{static_cast<float>(n), -static_cast<float>(n)};
  const std::vector<float> s_next{static_cast<float>(n) + 0.5f, 0.0f};
  memory.Push(s, n % 3, static_cast<float>(n), s_next, n % 2 == 0, 0.5f + 0.01f * n);
}

TEST(ReplayMemoryTest, RingOverwritesTheOldestFirst) {
  ReplayMemory memory(4, 2);
  EXPECT_EQ(memory.size(), 0);
  for (int n = 0; n < 3; ++n) PushNumbered(memory, n);
  EXPECT_EQ(memory.size(), 3);
  EXPECT_EQ(memory.head(), 3);
  for (int n = 3; n < 10; ++n) PushNumbered(memory, n);
  // Ten pushes into four slots: slot k holds the last n with n % 4 == k, i.e. 8, 9, 6, 7.
  EXPECT_EQ(memory.size(), 4);
  EXPECT_EQ(memory.capacity(), 4);
  EXPECT_EQ(memory.pushes(), 10);
  EXPECT_EQ(memory.head(), 2);
  const std::vector<int> expected{8, 9, 6, 7};
  for (int slot = 0; slot < 4; ++slot) {
    const int n = expected[slot];
    EXPECT_EQ(memory.reward(slot), static_cast<float>(n));
    EXPECT_EQ(memory.action(slot), n % 3);
    EXPECT_EQ(memory.done(slot), n % 2 == 0);
    EXPECT_EQ(memory.discount(slot), 0.5f + 0.01f * n);
    EXPECT_EQ(memory.state(slot)[0], static_cast<float>(n));
    EXPECT_EQ(memory.state(slot)[1], -static_cast<float>(n));
    EXPECT_EQ(memory.next_state(slot)[0], static_cast<float>(n) + 0.5f);
  }
}

TEST(ReplayMemoryTest, GatherCopiesTheSampledTransitions) {
  ReplayMemory memory(8, 2);
  for (int n = 0; n < 8; ++n) PushNumbered(memory, n);
  const std::vector<int> indices{5, 0, 5};
  ReplayMemory::Matrix s(2, 3), s_next(2, 3);
  std::vector<int> a(3);
  std::vector<float> r(3), d(3), g(3);
  memory.Gather(indices, s, a, r, s_next, d, g);
  for (int b = 0; b < 3; ++b) {
    const int n = indices[b];
    EXPECT_EQ(s(0, b), static_cast<float>(n));
    EXPECT_EQ(s_next(0, b), static_cast<float>(n) + 0.5f);
    EXPECT_EQ(a[b], n % 3);
    EXPECT_EQ(r[b], static_cast<float>(n));
    EXPECT_EQ(d[b], n % 2 == 0 ? 1.0f : 0.0f);
    EXPECT_EQ(g[b], 0.5f + 0.01f * n);
  }
}

TEST(ReplayMemoryTest, SamplesOnlyTheFilledPart) {
  ReplayMemory memory(100, 2);
  for (int n = 0; n < 7; ++n) PushNumbered(memory, n);
  std::mt19937_64 rng(3);
  std::vector<int> indices(1000);
  memory.SampleIndices(rng, indices);
  for (int i : indices) {
    EXPECT_GE(i, 0);
    EXPECT_LT(i, 7);
  }
}

TEST(ReplayMemoryTest, SamplingIsUniform) {
  constexpr int kSlots = 20;
  constexpr int kDraws = 40000;
  ReplayMemory memory(kSlots, 2);
  for (int n = 0; n < kSlots + 5; ++n) PushNumbered(memory, n);  // full, and wrapped
  std::mt19937_64 rng(12345);
  std::vector<int> indices(kDraws);
  memory.SampleIndices(rng, indices);
  std::vector<int> counts(kSlots, 0);
  for (int i : indices) ++counts[i];
  const double expected = static_cast<double>(kDraws) / kSlots;
  double chi2 = 0;
  for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  // χ² with 19 degrees of freedom: P(χ² > 43.82) = 0.001 and P(χ² < 5.41) = 0.001. A sampler that
  // favoured any slot by a few percent, or one that cycled deterministically, would fall outside.
  EXPECT_LT(chi2, 43.82);
  EXPECT_GT(chi2, 5.41);
}

TEST(ReplayMemoryTest, SameSeedSameSample) {
  ReplayMemory memory(50, 2);
  for (int n = 0; n < 50; ++n) PushNumbered(memory, n);
  std::mt19937_64 a(9), b(9);
  std::vector<int> ia(64), ib(64);
  memory.SampleIndices(a, ia);
  memory.SampleIndices(b, ib);
  EXPECT_EQ(ia, ib);
}

}  // namespace
}  // namespace agent
