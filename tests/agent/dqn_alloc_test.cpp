// A learning step in the steady state allocates no memory (the brief's "no allocation in the
// steady-state update"): every buffer and workspace is sized at construction.
//
// Counting works by interposing malloc in this executable (operator new and Eigen's aligned_malloc
// both end in malloc). Sanitizer builds bring their own malloc, so there the test is skipped.

#include <atomic>
#include <cstddef>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "agent/dqn.h"

#if defined(__SANITIZE_ADDRESS__)
#define GAITLAB_COUNT_MALLOC 0
#else
#define GAITLAB_COUNT_MALLOC 1
#endif

#if GAITLAB_COUNT_MALLOC
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_mallocs{0};
}  // namespace

extern "C" void* __libc_malloc(std::size_t size);  // glibc's own allocator
extern "C" void* malloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1);
  return __libc_malloc(size);
}
#endif

namespace agent {
namespace {

TEST(DqnAllocationTest, SteadyStateLearnAllocatesNothing) {
#if !GAITLAB_COUNT_MALLOC
  GTEST_SKIP() << "malloc is the sanitizer's in this build";
#else
  for (const bool settling : {false, true})
    for (const bool double_dqn : {true, false}) {
      DqnConfig c;  // the default 64-64 network, batch 64
      c.replay_capacity = 2000;
      c.learning_starts = 100;
      c.double_dqn = double_dqn;
      if (settling) {  // n-step returns, a learning-rate schedule and the greedy average
        c.n_step = 3;
        c.lr_schedule = "cosine";
        c.lr_decay_steps = 1000;
        c.average_tau = 0.01;
      }
      Dqn dqn(5, 27, c, 1);
      std::mt19937_64 rng(2);
      std::normal_distribution<float> normal;
      std::vector<float> s(5), s_next(5);
      auto step = [&] {
        for (float& x : s_next) x = normal(rng);
        const int a = dqn.Act(s);
        dqn.Remember(s, a, normal(rng), s_next, false, false);
        dqn.Learn();
        s.swap(s_next);
      };
      for (int i = 0; i < 200; ++i) step();  // past the warm-up: learning runs every step
      ASSERT_GT(dqn.updates(), 0);
      g_mallocs = 0;
      g_counting = true;
      for (int i = 0; i < 50; ++i) step();
      g_counting = false;
      EXPECT_EQ(g_mallocs.load(), 0) << "double_dqn " << double_dqn << " settling " << settling;
      EXPECT_EQ(dqn.updates(), 151);
    }
#endif
}

TEST(DqnAllocationTest, CounterSeesAnAllocation) {
#if !GAITLAB_COUNT_MALLOC
  GTEST_SKIP() << "malloc is the sanitizer's in this build";
#else
  // The check above must be able to fail: a fresh vector and a fresh Eigen matrix each allocate.
  g_mallocs = 0;
  g_counting = true;
  auto* v = new std::vector<float>(1000);
  g_counting = false;
  delete v;
  EXPECT_GE(g_mallocs.load(), 1);
  g_mallocs = 0;
  g_counting = true;
  auto* m = new Eigen::MatrixXf(100, 100);
  g_counting = false;
  delete m;
  EXPECT_GE(g_mallocs.load(), 2);
#endif
}

}  // namespace
}  // namespace agent
