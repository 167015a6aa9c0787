// The real Dqn on problems whose answer is known: a deterministic chain with closed-form Q*, and
// a point on a line that must reach a goal.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "agent/dqn.h"

namespace agent {
namespace {

// Chain of kStates states 0 … kStates−1, one-hot encoded. Action 1 moves right, action 0 left
// (clamped at 0). Entering the last state pays 1 and ends the episode; every other step pays 0.
// With discount γ: V*(i) = γ^(N−2−i), Q*(i, right) = γ^(N−2−i), Q*(i, left) = γ·V*(max(i−1, 0)).
constexpr int kStates = 6;
constexpr int kLeft = 0;
constexpr int kRight = 1;

std::vector<float> OneHot(int i) {
  std::vector<float> s(kStates, 0.0f);
  s[i] = 1.0f;
  return s;
}

double ChainQStar(int i, int action, double gamma) {
  auto v = [&](int j) { return std::pow(gamma, kStates - 2 - j); };
  return action == kRight ? v(i) : gamma * v(std::max(i - 1, 0));
}

TEST(DqnLearningTest, ChainMdpMatchesClosedFormQ) {
  DqnConfig config;
  config.hidden = {32};
  config.gamma = 0.9;
  config.lr = 2e-3;
  config.replay_capacity = 5000;
  config.batch_size = 32;
  config.learning_starts = 200;
  config.tau = 0.02;
  // Q-learning is off-policy: a uniformly random behaviour visits every (s, a) and still learns Q*.
  config.epsilon_start = 1.0;
  config.epsilon_end = 1.0;
  Dqn dqn(kStates, 2, config, /*seed=*/7);

  std::mt19937_64 env_rng(11);
  std::uniform_int_distribution<int> start_state(0, kStates - 2);
  constexpr int kSteps = 6000;
  constexpr int kMaxEpisodeSteps = 20;
  int i = start_state(env_rng);
  int t = 0;
  for (int step = 0; step < kSteps; ++step) {
    const std::vector<float> s = OneHot(i);
    const int a = dqn.Act(s);
    const int next = a == kRight ? i + 1 : std::max(i - 1, 0);
    const bool terminal = next == kStates - 1;
    const bool truncated = !terminal && ++t == kMaxEpisodeSteps;
    dqn.Remember(s, a, terminal ? 1.0f : 0.0f, OneHot(next), terminal, truncated);
    dqn.Learn();
    if (terminal || truncated) {
      i = start_state(env_rng);
      t = 0;
    } else {
      i = next;
    }
  }
  EXPECT_GT(dqn.updates(), 0);
  for (int s = 0; s < kStates - 1; ++s) {
    const std::vector<float> q = dqn.QValues(OneHot(s));
    for (int a : {kLeft, kRight}) {
      const double q_star = ChainQStar(s, a, config.gamma);
      EXPECT_NEAR(q[a], q_star, 0.05 * q_star) << "state " << s << " action " << a;
    }
    EXPECT_EQ(dqn.ActGreedy(OneHot(s)), kRight) << "state " << s;
  }
}

// A point on [−1, 1] moves by −0.1, 0 or +0.1 per step (clamped at the ends) and must come within
// 0.05 of the goal, which pays 1 and ends the episode.
struct PointOnLine {
  static constexpr float kGoal = 0.6f;
  static constexpr float kReach = 0.05f;
  static constexpr float kStep = 0.1f;
  static constexpr int kMaxSteps = 50;
  float x = 0;
  // Returns (reward, terminal).
  std::pair<float, bool> Step(int action) {
    x = std::clamp(x + kStep * static_cast<float>(action - 1), -1.0f, 1.0f);
    const bool reached = std::abs(x - kGoal) <= kReach;
    return {reached ? 1.0f : 0.0f, reached};
  }
};

// Trains a Dqn for a fixed budget; true when its greedy policy then reaches the goal from 21 starts
// across the line, each within 3 steps of the shortest path.
bool SolvesPointOnLine(std::uint64_t seed, int n_step = 1) {
  DqnConfig config;
  config.n_step = n_step;
  config.hidden = {32, 32};
  config.gamma = 0.95;
  config.replay_capacity = 10000;
  config.batch_size = 32;
  config.learning_starts = 300;
  config.tau = 0.01;
  config.epsilon_decay_steps = 3000;
  config.epsilon_end = 0.1;
  Dqn dqn(1, 3, config, seed);

  std::mt19937_64 env_rng(seed + 1000);
  std::uniform_real_distribution<float> start(-1.0f, 1.0f);
  constexpr int kBudget = 6000;
  PointOnLine env;
  env.x = start(env_rng);
  int t = 0;
  for (int step = 0; step < kBudget; ++step) {
    const float s = env.x;
    const int a = dqn.Act({&s, 1});
    const auto [r, terminal] = env.Step(a);
    const float s_next = env.x;
    const bool truncated = !terminal && ++t == PointOnLine::kMaxSteps;
    dqn.Remember({&s, 1}, a, r, {&s_next, 1}, terminal, truncated);
    dqn.Learn();
    if (terminal || truncated) {
      env.x = start(env_rng);
      t = 0;
    }
  }
  constexpr int kStarts = 21;
  constexpr int kSlack = 3;
  for (int k = 0; k < kStarts; ++k) {
    PointOnLine test;
    test.x = -1.0f + 2.0f * static_cast<float>(k) / (kStarts - 1);
    if (std::abs(test.x - PointOnLine::kGoal) <= PointOnLine::kReach) continue;
    const int shortest = static_cast<int>(std::ceil(
        (std::abs(test.x - PointOnLine::kGoal) - PointOnLine::kReach) / PointOnLine::kStep - 1e-4));
    bool reached = false;
    for (int n = 0; n < shortest + kSlack && !reached; ++n) {
      const float s = test.x;
      reached = test.Step(dqn.ActGreedy({&s, 1})).second;
    }
    if (!reached) return false;
  }
  return true;
}

TEST(DqnLearningTest, PointOnLineSolvedForMostSeeds) {
  int solved = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) solved += SolvesPointOnLine(seed) ? 1 : 0;
  EXPECT_GE(solved, 4);
}

TEST(DqnLearningTest, PointOnLineSolvedWithThreeStepReturns) {
  int solved = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) solved += SolvesPointOnLine(seed, 3) ? 1 : 0;
  EXPECT_GE(solved, 4);
}

}  // namespace
}  // namespace agent
