// Acting and learning speed of the DQN for the gait task's networks (state 5; 27 or 125 actions),
// and how the learning step grows with the hidden width and the batch.
//
//   build/tests/agent_bench --benchmark_counters_tabular=true
//   tests/bench/compare_torch.sh          (the learning step beside its PyTorch peer)
//
// Counters: acts_per_s / updates_per_s; flop_per_update, the floating-point work gaitlab's step
// executes, and GFLOP_per_s, its rate, to set against BM_FmaPeak's (the core's measured peak);
// dense_flop_per_update, the work of the dense formulation (every output of every forward pass and
// a dense output-layer gradient, as the PyTorch peer and gaitlab before its kernels compute it).

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "agent/adam.h"
#include "agent/dqn.h"
#include "agent/mlp.h"
#include "agent/simd.h"

namespace {

constexpr int kStateDim = 5;
constexpr int kBatch = 64;
constexpr int kReplayFill = 10000;

struct Net {
  std::vector<int> hidden;
  int actions;
};
// The quick start's network, and the 5-level action set's with wider layers.
const Net kNets[] = {{{64, 64}, 27}, {{128, 128}, 125}};

std::string Name(const Net& net) {
  std::string s = std::to_string(kStateDim);
  for (int h : net.hidden) s += "-" + std::to_string(h);
  return s + "-" + std::to_string(net.actions);
}

agent::DqnConfig Config(const Net& net, bool double_dqn, int batch) {
  agent::DqnConfig c;
  c.hidden = net.hidden;
  c.batch_size = batch;
  c.replay_capacity = kReplayFill * 2;
  c.learning_starts = batch;
  c.double_dqn = double_dqn;
  return c;
}

// Floating-point operations of one learning step at batch B. Of the L layers, the hidden ones
// (0 … L−2) have W_h weights (W_0 of them in the first layer) and N_h biases; the output layer maps
// H units to A actions; P parameters in all.
//   full forward pass (Double DQN: online on s' for a*; else target on s'): 2(W_h + HA)B + (N_h +
//   A)B ForwardRows (online on s; Double DQN: target on s' at a*): 2W_hB + N_hB + 2HB + B
//   BackwardRows: output layer 2HB + B, its δ HB; hidden dL/dW 2W_hB, dL/db N_hB, δ 2(W_h − W_0)B
//   gradient norm 2P, Adam 12P (moments 6, bias-corrected step 6), Polyak 3P.
// The dense formulation runs full forward passes throughout (3 for Double DQN, else 2) and a dense
// backward pass, 2WB + NB + 2(W − W_0)B with W = W_h + HA and N = N_h + A.
// ReLU, argmax and the TD target are comparisons or O(B) and are left out.
struct FlopCount {
  double executed;
  double dense;
};
FlopCount FlopPerUpdate(const Net& net, bool double_dqn, int batch) {
  std::vector<int> sizes{kStateDim};
  sizes.insert(sizes.end(), net.hidden.begin(), net.hidden.end());
  double w_h = 0, n_h = 0;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
    w_h += static_cast<double>(sizes[l]) * sizes[l + 1];
    n_h += sizes[l + 1];
  }
  const double w_0 = sizes.size() > 1 ? static_cast<double>(sizes[0]) * sizes[1] : 0.0;
  const double h = sizes.back();
  const double a = net.actions;
  const double w = w_h + h * a;
  const double n = n_h + a;
  const double p = w + n;
  const double b = batch;
  const double optimiser = (2 + 12 + 3) * p;
  const double full_forward = 2 * w * b + n * b;
  const double rows_forward = 2 * w_h * b + n_h * b + 2 * h * b + b;
  const double backward = 3 * h * b + b + 2 * w_h * b + n_h * b + 2 * (w_h - w_0) * b;
  const double dense_backward = 2 * w * b + n * b + 2 * (w - w_0) * b;
  return {.executed = full_forward + (double_dqn ? 2 : 1) * rows_forward + backward + optimiser,
          .dense = (double_dqn ? 3 : 2) * full_forward + dense_backward + optimiser};
}

std::vector<float> RandomState(std::mt19937_64& rng) {
  std::normal_distribution<float> normal;
  std::vector<float> s(kStateDim);
  for (float& x : s) x = normal(rng);
  return s;
}

void SetRate(benchmark::State& state, const char* name, double per_iteration) {
  state.counters[name] = benchmark::Counter(static_cast<double>(state.iterations()) * per_iteration,
                                            benchmark::Counter::kIsRate);
}

// The core's multiply-add throughput: independent chains of vector multiply-adds, more of them than
// the FMA latency times the issue width, 2 flops per lane each. The roofline of GFLOP_per_s.
void BM_FmaPeak(benchmark::State& state) {
  using V = agent::simd::Vector<float>;
  constexpr int kChains = agent::simd::kRegisters - 4;  // the rest hold a, b and the loop
  constexpr int kSteps = 1 << 14;
  V acc[kChains];
  for (int c = 0; c < kChains; ++c) acc[c] = V{} + 1e-3f * static_cast<float>(c);
  const V a = V{} + 0.999999f;
  const V b = V{} + 1e-7f;
  for (auto _ : state) {
    for (int i = 0; i < kSteps; ++i) {
#pragma GCC unroll 32
      for (int c = 0; c < kChains; ++c) acc[c] = acc[c] * a + b;
    }
    benchmark::DoNotOptimize(acc);
  }
  SetRate(state, "GFLOP_per_s", 2e-9 * kSteps * kChains * agent::simd::kLanes<float>);
  state.SetLabel(std::to_string(agent::simd::kVectorBytes * 8) + "-bit vectors");
}

void BM_ActGreedy(benchmark::State& state) {
  const Net& net = kNets[state.range(0)];
  agent::Dqn dqn(kStateDim, net.actions, Config(net, true, kBatch), 1);
  std::mt19937_64 rng(2);
  const std::vector<float> s = RandomState(rng);
  for (auto _ : state) benchmark::DoNotOptimize(dqn.ActGreedy(s));
  SetRate(state, "acts_per_s", 1.0);
  state.SetLabel(Name(net));
}

// One learning step as the trainer runs it: store one transition, then a gradient step and a
// Polyak update. Args: hidden width (both layers), actions, Double DQN, batch.
void BM_LearnStep(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const Net net{{width, width}, static_cast<int>(state.range(1))};
  const bool double_dqn = state.range(2) != 0;
  const int batch = static_cast<int>(state.range(3));
  agent::Dqn dqn(kStateDim, net.actions, Config(net, double_dqn, batch), 1);
  std::mt19937_64 rng(2);
  std::uniform_int_distribution<int> action(0, net.actions - 1);
  std::normal_distribution<float> normal;
  std::vector<float> s = RandomState(rng);
  for (int i = 0; i < kReplayFill; ++i) {
    const std::vector<float> s_next = RandomState(rng);
    dqn.Remember(s, action(rng), normal(rng), s_next, false, false);
    s = s_next;
  }
  const std::vector<float> s_next = RandomState(rng);
  for (auto _ : state) {
    dqn.Remember(s, action(rng), 0.5f, s_next, false, false);
    benchmark::DoNotOptimize(dqn.Learn());
  }
  const FlopCount flop = FlopPerUpdate(net, double_dqn, batch);
  SetRate(state, "updates_per_s", 1.0);
  SetRate(state, "GFLOP_per_s", flop.executed * 1e-9);
  state.counters["flop_per_update"] = flop.executed;
  state.counters["dense_flop_per_update"] = flop.dense;
  state.SetLabel(Name(net) + (double_dqn ? " double" : " vanilla") + " batch " +
                 std::to_string(batch));
}

// The learning step's parts, to see where its time goes: one full forward pass at batch 64, one
// ForwardRows + BackwardRows, one Adam step on all parameters.
void BM_ForwardBatch(benchmark::State& state) {
  const Net& net = kNets[state.range(0)];
  agent::Mlp<float> mlp(kStateDim, net.hidden, net.actions);
  std::mt19937_64 rng(3);
  mlp.InitializeHe(rng);
  auto ws = mlp.MakeWorkspace(kBatch);
  const Eigen::MatrixXf x = Eigen::MatrixXf::Random(kStateDim, kBatch);
  for (auto _ : state) benchmark::DoNotOptimize(mlp.Forward(x, ws).data());
  SetRate(state, "GFLOP_per_s", 2e-9 * static_cast<double>(mlp.MultiplyAddsPerSample()) * kBatch);
  state.SetLabel(Name(net));
}

void BM_ForwardBackwardRows(benchmark::State& state) {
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
  for (auto _ : state) {
    mlp.ForwardRows(x, actions, ws);
    mlp.BackwardRows(grad_q, ws, gradient);
    benchmark::DoNotOptimize(gradient.data());
  }
  state.SetLabel(Name(net));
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
  state.SetLabel(Name(net));
}

BENCHMARK(BM_FmaPeak);
BENCHMARK(BM_ActGreedy)->Arg(0)->Arg(1);
BENCHMARK(BM_ForwardBatch)->Arg(0)->Arg(1);
BENCHMARK(BM_ForwardBackwardRows)->Arg(0)->Arg(1);
BENCHMARK(BM_AdamStep)->Arg(0)->Arg(1);
// The two nets, Double DQN and vanilla, at batch 64; then the quick start's Double DQN with
// hidden width 64/128/256 × batch 32/64/128.
BENCHMARK(BM_LearnStep)
    ->ArgNames({"width", "actions", "double", "batch"})
    ->Args({64, 27, 1, 64})
    ->Args({128, 125, 1, 64})
    ->Args({64, 27, 0, 64})
    ->Args({128, 125, 0, 64})
    ->ArgsProduct({{64, 128, 256}, {27}, {1}, {32, 128}})
    ->Args({128, 27, 1, 64})
    ->Args({256, 27, 1, 64});

}  // namespace
