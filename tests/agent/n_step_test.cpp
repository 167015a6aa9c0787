// n-step returns against hand computations: the sums, the discounts, and the three ends of an
// episode (n steps in, terminal, truncated), including episodes shorter than n.

#include "agent/n_step.h"

#include <vector>

#include <gtest/gtest.h>

namespace agent {
namespace {

// What an emitted transition held, copied out of the spans.
struct Emitted {
  float s = 0;
  int action = 0;
  float reward = 0;
  float s_next = 0;
  bool terminal = false;
  float discount = 0;
};

// Steps k = 0, 1, … of a one-value state s_k = k, action k, reward 2^k.
struct Episode {
  NStepAccumulator acc;
  std::vector<Emitted> out;
  int k = 0;
  explicit Episode(int n, double gamma) : acc(n, gamma, 1) {}
  void Step(bool terminal = false, bool truncated = false) {
    const float s = static_cast<float>(k);
    const float s_next = static_cast<float>(k + 1);
    acc.Add({&s, 1}, k, static_cast<float>(1 << k), {&s_next, 1}, terminal, truncated,
            [&](const NStepTransition& t) {
              ASSERT_EQ(t.s.size(), 1u);
              ASSERT_EQ(t.s_next.size(), 1u);
              out.push_back({t.s[0], t.action, t.reward, t.s_next[0], t.terminal, t.discount});
            });
    ++k;
  }
};

TEST(NStepTest, ThreeStepReturnsByHand) {
  // γ = 0.5, rewards 1, 2, 4, 8.
  Episode e(3, 0.5);
  e.Step();
  e.Step();
  EXPECT_TRUE(e.out.empty()) << "nothing is complete before 3 steps";
  EXPECT_EQ(e.acc.held(), 2);
  e.Step();
  ASSERT_EQ(e.out.size(), 1u);
  // R_0 = 1 + 0.5·2 + 0.25·4 = 3, bootstrapping from s_3 with γ³ = 0.125.
  EXPECT_EQ(e.out[0].s, 0.0f);
  EXPECT_EQ(e.out[0].action, 0);
  EXPECT_FLOAT_EQ(e.out[0].reward, 3.0f);
  EXPECT_EQ(e.out[0].s_next, 3.0f);
  EXPECT_FALSE(e.out[0].terminal);
  EXPECT_FLOAT_EQ(e.out[0].discount, 0.125f);
  EXPECT_EQ(e.acc.held(), 2);
}

TEST(NStepTest, TerminationFlushesEveryHeldStepWithoutBootstrap) {
  Episode e(3, 0.5);
  for (int i = 0; i < 3; ++i) e.Step();
  e.Step(/*terminal=*/true);  // reward 8, into s_4, the MDP ends
  ASSERT_EQ(e.out.size(), 4u);
  // R_1 = 2 + 0.5·4 + 0.25·8 = 6; R_2 = 4 + 0.5·8 = 8; R_3 = 8; all from s_4 and terminal.
  const std::vector<float> returns{3, 6, 8, 8};
  const std::vector<float> discounts{0.125f, 0.125f, 0.25f, 0.5f};
  for (int i = 1; i < 4; ++i) {
    EXPECT_EQ(e.out[i].s, static_cast<float>(i));
    EXPECT_EQ(e.out[i].action, i);
    EXPECT_FLOAT_EQ(e.out[i].reward, returns[i]);
    EXPECT_EQ(e.out[i].s_next, 4.0f);
    EXPECT_TRUE(e.out[i].terminal);
    EXPECT_FLOAT_EQ(e.out[i].discount, discounts[i]) << i;
  }
  EXPECT_EQ(e.acc.held(), 0);
}

TEST(NStepTest, TruncationFlushesAndBootstrapsFromTheStateReturned) {
  Episode e(3, 0.5);
  for (int i = 0; i < 3; ++i) e.Step();
  e.Step(false, /*truncated=*/true);
  ASSERT_EQ(e.out.size(), 4u);
  const std::vector<float> returns{3, 6, 8, 8};
  const std::vector<float> discounts{0.125f, 0.125f, 0.25f, 0.5f};
  for (int i = 1; i < 4; ++i) {
    EXPECT_FLOAT_EQ(e.out[i].reward, returns[i]);
    EXPECT_EQ(e.out[i].s_next, 4.0f) << "every held step bootstraps from the last state returned";
    EXPECT_FALSE(e.out[i].terminal) << "a truncation keeps the bootstrap";
    EXPECT_FLOAT_EQ(e.out[i].discount, discounts[i]);
  }
}

TEST(NStepTest, EpisodeShorterThanNAndTheNextEpisodeApart) {
  Episode e(5, 0.9);
  e.Step();                           // reward 1
  e.Step(false, /*truncated=*/true);  // reward 2: a 2-step episode
  ASSERT_EQ(e.out.size(), 2u);
  EXPECT_FLOAT_EQ(e.out[0].reward, 1.0f + 0.9f * 2.0f);
  EXPECT_FLOAT_EQ(e.out[0].discount, 0.81f);
  EXPECT_FLOAT_EQ(e.out[1].reward, 2.0f);
  EXPECT_FLOAT_EQ(e.out[1].discount, 0.9f);
  // A new episode: its first return holds none of the last one's rewards.
  e.Step(/*terminal=*/true);  // reward 4, a 1-step episode
  ASSERT_EQ(e.out.size(), 3u);
  EXPECT_EQ(e.out[2].s, 2.0f);
  EXPECT_FLOAT_EQ(e.out[2].reward, 4.0f);
  EXPECT_TRUE(e.out[2].terminal);
}

TEST(NStepTest, TruncateLaterIsTruncatingAtTheLastStep) {
  // A caller that let the episode go on and then stopped it gets what `truncated` on the last step
  // would have given.
  Episode now(3, 0.5), later(3, 0.5);
  for (int i = 0; i < 4; ++i) now.Step(false, i == 3);
  for (int i = 0; i < 4; ++i) later.Step();
  later.acc.Truncate([&](const NStepTransition& t) {
    later.out.push_back({t.s[0], t.action, t.reward, t.s_next[0], t.terminal, t.discount});
  });
  ASSERT_EQ(later.out.size(), now.out.size());
  for (std::size_t i = 0; i < now.out.size(); ++i) {
    EXPECT_EQ(later.out[i].s, now.out[i].s);
    EXPECT_EQ(later.out[i].reward, now.out[i].reward);
    EXPECT_EQ(later.out[i].s_next, now.out[i].s_next);
    EXPECT_EQ(later.out[i].terminal, now.out[i].terminal);
    EXPECT_EQ(later.out[i].discount, now.out[i].discount);
  }
  EXPECT_EQ(later.acc.held(), 0);
}

TEST(NStepTest, OneStepIsTheTransitionItself) {
  Episode e(1, 0.97);
  for (int i = 0; i < 4; ++i) {
    e.Step(false, i == 3);
    ASSERT_EQ(e.out.size(), static_cast<std::size_t>(i + 1));
    EXPECT_EQ(e.out[i].reward, static_cast<float>(1 << i)) << "exactly the reward";
    EXPECT_EQ(e.out[i].discount, static_cast<float>(0.97)) << "exactly γ";
    EXPECT_EQ(e.out[i].s_next, static_cast<float>(i + 1));
  }
}

TEST(NStepTest, HeldStepsRoundTrip) {
  Episode e(4, 0.5);
  for (int i = 0; i < 6; ++i) e.Step();  // 3 held after the ring wrapped
  NStepAccumulator copy(4, 0.5, 1);
  copy.Restore(e.acc.held_states(), e.acc.held_actions(), e.acc.held_rewards(), e.acc.held_next());
  EXPECT_EQ(e.acc.held_next(), (std::vector<float>{6}));
  EXPECT_EQ(copy.held(), 3);
  EXPECT_EQ(copy.held_states(), (std::vector<float>{3, 4, 5}));
  EXPECT_EQ(copy.held_actions(), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(copy.held_rewards(), (std::vector<float>{8, 16, 32}));
  // Both finish the episode alike.
  std::vector<float> a, b;
  const float s = 6, s_next = 7;
  auto add = [&](NStepAccumulator& acc, std::vector<float>& returns) {
    acc.Add({&s, 1}, 6, 64, {&s_next, 1}, true, false,
            [&](const NStepTransition& t) { returns.push_back(t.reward); });
  };
  add(e.acc, a);
  add(copy, b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size(), 4u);
}

}  // namespace
}  // namespace agent
