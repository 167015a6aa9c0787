// Acting and learning speed of the DQN for the gait task's networks (state 5; 27 or 125 actions).
//
//   build/tests/agent_bench --benchmark_counters_tabular=true
//
// Counters: acts_per_s / updates_per_s, flop_per_update (the count below) and GFLOP_per_s, so the
// fraction of the core's peak can be read off.

#include <cstdint>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "agent/adam.h"
#include "agent/dqn.h"
#include "agent/mlp.h"

namespace {

constexpr int kStateDim = 5;
constexpr int kBatch = 64;
constexpr int kReplayFill = 10000;

struct Net {
  std::vector<int> hidden;
  int actions;
};
const Net kNets[] = {{{64, 64}, 27}, {{128, 128}, 125}};

agent::DqnConfig Config(const Net& net, bool double_dqn) {
  agent::DqnConfig c;
  c.hidden = net.hidden;
  c.batch_size = kBatch;
  c.replay_capacity = kReplayFill * 2;
  c.learning_starts = kBatch;
  c.double_dqn = double_dqn;
  return c;
}

// Floating-point operations of one learning step at batch B, for W weights (multiply-adds per
// sample), W0 of them in the first layer, N = Σ layer widths (biases) and P parameters:
//   forward passes (online on s, target on s', and online on s' for Double DQN): 2WB + NB each;
//   backward: dL/dW = δ·aᵀ 2WB, dL/db NB, δ_prev = Wᵀδ 2(W − W0)B (none below the first layer);
//   gradient norm 2P, Adam 12P (moments 6, bias-corrected step 6), Polyak 3P.
// ReLU, argmax and the TD target are comparisons or O(B) and are left out.
double FlopPerUpdate(const Net& net, bool double_dqn) {
  std::vector<int> sizes{kStateDim};
  sizes.insert(sizes.end(), net.hidden.begin(), net.hidden.end());
  sizes.push_back(net.actions);
  double w = 0, n = 0;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
    w += static_cast<double>(sizes[l]) * sizes[l + 1];
    n += sizes[l + 1];
  }
  const double w0 = static_cast<double>(sizes[0]) * sizes[1];
  const double p = w + n;
  const double b = kBatch;
  const double forward = 2 * w * b + n * b;
  const double backward = 2 * w * b + n * b + 2 * (w - w0) * b;
  return (double_dqn ? 3 : 2) * forward + backward + (2 + 12 + 3) * p;
}

std::vector<float> RandomState(std::mt19937_64& rng) {
  std::normal_distribution<float> normal;
  std::vector<float> s(kStateDim);
  for (float& x : s) x = normal(rng);
  return s;
}

void BM_ActGreedy(benchmark::State& state) {
  const Net& net = kNets[state.range(0)];
  agent::Dqn dqn(kStateDim, net.actions, Config(net, true), 1);
  std::mt19937_64 rng(2);
  const std::vector<float> s = RandomState(rng);
  for (auto _ : state) benchmark::DoNotOptimize(dqn.ActGreedy(s));
  state.counters["acts_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(net.actions == 27 ? "5-64-64-27" : "5-128-128-125");
}

void BM_LearnStep(benchmark::State& state) {
  const Net& net = kNets[state.range(0)];
  const bool double_dqn = state.range(1) != 0;
  agent::Dqn dqn(kStateDim, net.actions, Config(net, double_dqn), 1);
  std::mt19937_64 rng(2);
  std::uniform_int_distribution<int> action(0, net.actions - 1);
  std::normal_distribution<float> normal;
  std::vector<float> s = RandomState(rng);
  for (int i = 0; i < kReplayFill; ++i) {
    const std::vector<float> s_next = RandomState(rng);
    dqn.Remember(s, action(rng), normal(rng), s_next, false);
    s = s_next;
  }
  // Each iteration: store one transition, then one gradient step and a Polyak update.
  const std::vector<float> s_next = RandomState(rng);
  for (auto _ : state) {
    dqn.Remember(s, action(rng), 0.5f, s_next, false);
    benchmark::DoNotOptimize(dqn.Learn());
  }
  const double flop = FlopPerUpdate(net, double_dqn);
  const auto iterations = static_cast<double>(state.iterations());
  state.counters["updates_per_s"] = benchmark::Counter(iterations, benchmark::Counter::kIsRate);
  state.counters["flop_per_update"] = flop;
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(iterations * flop * 1e-9, benchmark::Counter::kIsRate);
  state.SetLabel(std::string(net.actions == 27 ? "5-64-64-27" : "5-128-128-125") +
                 (double_dqn ? " double" : " vanilla"));
}

// The learning step's parts, to see where its time goes: one forward pass at batch 64, one
// backward pass, one Adam step on all parameters.
void BM_ForwardBatch(benchmark::State& state) {
  const Net& net = kNets[state.range(0)];
  agent::Mlp<float> mlp(kStateDim, net.hidden, net.actions);
  std::mt19937_64 rng(3);
  mlp.InitializeHe(rng);
  auto ws = mlp.MakeWorkspace(kBatch);
  const Eigen::MatrixXf x = Eigen::MatrixXf::Random(kStateDim, kBatch);
  for (auto _ : state) benchmark::DoNotOptimize(mlp.Forward(x, ws).data());
  const double flop = 2.0 * static_cast<double>(mlp.MultiplyAddsPerSample()) * kBatch;
  state.counters["GFLOP_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * flop * 1e-9, benchmark::Counter::kIsRate);
}

void BM_BackwardBatch(benchmark::State& state) {
  const Net& net = kNets[state.range(0)];
  agent::Mlp<float> mlp(kStateDim, net.hidden, net.actions);
  std::mt19937_64 rng(3);
  mlp.InitializeHe(rng);
  auto ws = mlp.MakeWorkspace(kBatch);
  const Eigen::MatrixXf x = Eigen::MatrixXf::Random(kStateDim, kBatch);
  std::uniform_int_distribution<int> action(0, net.actions - 1);
  std::vector<int> actions(kBatch);
  for (int& a : actions) a = action(rng);
  const std::vector<float> grad_q(kBatch, 0.01f);
  std::vector<float> gradient(mlp.num_parameters());
  mlp.ForwardRows(x, actions, ws);
  for (auto _ : state) {
    mlp.BackwardRows(grad_q, ws, gradient);
    benchmark::DoNotOptimize(gradient.data());
  }
  const double w = static_cast<double>(mlp.MultiplyAddsPerSample());
  const double flop = (4.0 * w - 2.0 * kStateDim * net.hidden.front()) * kBatch;
  state.counters["GFLOP_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * flop * 1e-9, benchmark::Counter::kIsRate);
}

void BM_AdamStep(benchmark::State& state) {
  const Net& net = kNets[state.range(0)];
  agent::Mlp<float> mlp(kStateDim, net.hidden, net.actions);
  std::vector<float> gradient(mlp.num_parameters(), 1e-3f);
  agent::Adam<float> adam(mlp.num_parameters(), {.max_grad_norm = 10.0});
  for (auto _ : state) {
    adam.Step(mlp.parameters(), gradient);
    benchmark::DoNotOptimize(mlp.parameters().data());
  }
}

BENCHMARK(BM_ActGreedy)->Arg(0)->Arg(1);
BENCHMARK(BM_ForwardBatch)->Arg(0)->Arg(1);
BENCHMARK(BM_BackwardBatch)->Arg(0)->Arg(1);
BENCHMARK(BM_AdamStep)->Arg(0)->Arg(1);
BENCHMARK(BM_LearnStep)->Args({0, 1})->Args({1, 1})->Args({0, 0})->Args({1, 0});

}  // namespace
