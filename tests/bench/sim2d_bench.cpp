// Cost of the simulated limb: one control step (0 and 7 kg), a Reset, the reference mechanics; and,
// for choosing sim.substeps / sim.velocity_iterations, how well each setting does what it is told.
//   build-NAME/tests/bench/sim2d_bench   (or with --benchmark_filter=...)
#include <cmath>
#include <memory>
#include <numbers>

#include <benchmark/benchmark.h>

#include "hw/motor_protocol.h"
#include "sim2d/box2d/sim_limb.h"
#include "sim2d/dynamics.h"
#include "sim2d/kinematics.h"

namespace sim2d {
namespace {

using box2d::SimLimb;

constexpr double kPi = std::numbers::pi;
const JointVector kHome(0.9, -1.6, 0.4);  // endpoint 5 cm above the ground, nothing touching

// The limb's wire, as in training: the default motors' protocol (MIT).
std::shared_ptr<const WireModel> Wire() {
  return hw::MakeMotorProtocol(hw::MotorBusConfig{}, MotorConfig{});
}

LoadConfig Load(double mass_kg) {
  LoadConfig load;
  load.mass_kg = mass_kg;
  return load;
}

SimConfig Stepping(int substeps, int velocity_iterations) {
  SimConfig sim;
  sim.substeps = substeps;
  sim.velocity_iterations = velocity_iterations;
  return sim;
}

// Accuracy of a stepping setting: the worst one-step speed error (unloaded, % of the command),
// the worst chain stretch (|body − FK|, µm) and the worst RMS |τ − ID| (N·m) over a 1 s motion
// at 7 kg.
void MeasureAccuracy(benchmark::State& state, const SimConfig& cfg) {
  SimLimb bare(cfg, LimbConfig{}, Load(0.0), TerrainConfig{}, MotorConfig{}, Wire());
  double speed_err = 0;
  for (const JointVector& cmd :
       {JointVector(0.5, 0, 0), JointVector(0.25, -0.25, 0.25), JointVector(-0.5, 0.5, -0.5)}) {
    bare.Reset(kHome);
    bare.Command(cmd);
    bare.Advance();
    for (int i = 0; i < kNumJoints; ++i) {
      if (cmd[i] != 0) {
        speed_err = std::max(speed_err, std::abs(bare.state().omega_rad_s[i] / cmd[i] - 1));
      }
    }
  }
  SimLimb heavy(cfg, LimbConfig{}, Load(7.0), TerrainConfig{}, MotorConfig{}, Wire());
  heavy.Reset(kHome);
  double stretch = 0, sq_err = 0;
  JointVector q_prev = heavy.state().q_rad, w_prev = heavy.state().omega_rad_s;
  const double dt = heavy.control_period_s();
  const int steps = static_cast<int>(1.0 / dt);
  for (int k = 0; k < steps; ++k) {
    heavy.Command(0.5 * JointVector(std::sin(2 * kPi * 1.3 * k * dt),
                                    std::sin(2 * kPi * 0.7 * k * dt),
                                    std::sin(2 * kPi * 1.9 * k * dt)));
    heavy.Advance();
    const LimbState& s = heavy.state();
    const auto bodies = heavy.BodyPositionsForTest();
    for (int i = 0; i <= kNumJoints; ++i)
      stretch = std::max(stretch, (bodies[i] - s.p_W_m[i]).norm());
    const JointVector id = heavy.dynamics().InverseDynamics(
        0.5 * (q_prev + s.q_rad), 0.5 * (w_prev + s.omega_rad_s), (s.omega_rad_s - w_prev) / dt);
    if (k > 0) sq_err += (s.tau_nm - id).squaredNorm() / kNumJoints;
    q_prev = s.q_rad;
    w_prev = s.omega_rad_s;
  }
  state.counters["speed_err_%"] = 100 * speed_err;
  state.counters["stretch_um"] = 1e6 * stretch;
  state.counters["tau_id_rms_Nm"] = std::sqrt(sq_err / (steps - 1));
}

// One control step under a changing command. Args: load kg, substeps, velocity iterations.
void BM_ControlStep(benchmark::State& state) {
  const double mass = static_cast<double>(state.range(0));
  const SimConfig cfg =
      Stepping(static_cast<int>(state.range(1)), static_cast<int>(state.range(2)));
  SimLimb sim(cfg, LimbConfig{}, Load(mass), TerrainConfig{}, MotorConfig{}, Wire());
  sim.Reset(kHome);
  int k = 0;
  for (auto _ : state) {
    // A slow sweep keeps the limb in free space however long the benchmark runs.
    const double phase = 2 * kPi * 0.5 * (k++) * cfg.control_period_s;
    sim.Command(0.5 * JointVector(std::sin(phase), -std::sin(phase), std::cos(phase)));
    sim.Advance();
    benchmark::DoNotOptimize(sim.state().tau_nm);
  }
  state.SetItemsProcessed(state.iterations());  // items/s = control steps per second
  MeasureAccuracy(state, cfg);
}
BENCHMARK(BM_ControlStep)
    ->ArgNames({"load_kg", "substeps", "vel_iters"})
    ->Args({0, 10, 10})
    ->Args({7, 10, 10})
    ->Args({7, 1, 8})
    ->Args({7, 5, 10})
    ->Args({7, 10, 4})
    ->Args({7, 10, 20})
    ->Args({7, 20, 10});

// Args: load kg, 1 = Reset builds a fresh world (the default), 0 = it re-poses the old one.
void BM_Reset(benchmark::State& state) {
  SimConfig cfg;
  cfg.reset_rebuilds_world = state.range(1) != 0;
  SimLimb sim(cfg, LimbConfig{}, Load(static_cast<double>(state.range(0))), TerrainConfig{},
              MotorConfig{}, Wire());
  for (auto _ : state) {
    sim.Reset(kHome);
    benchmark::DoNotOptimize(sim.state().q_rad);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Reset)->ArgNames({"load_kg", "rebuild"})->Args({0, 1})->Args({7, 1})->Args({7, 0});

// Building the world (no settling: the constructor only poses the limb).
void BM_Construct(benchmark::State& state) {
  for (auto _ : state) {
    SimLimb sim(SimConfig{}, LimbConfig{}, Load(7.0), TerrainConfig{}, MotorConfig{}, Wire());
    benchmark::DoNotOptimize(sim.state().q_rad);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Construct);

void BM_InverseDynamics(benchmark::State& state) {
  const LimbDynamics dynamics(LimbConfig{}, Load(7.0), 9.81);
  JointVector q = kHome;
  const JointVector qd(0.3, -0.2, 0.5), qdd(1.0, -2.0, 3.0);
  for (auto _ : state) {
    q[0] += 1e-9;  // defeat hoisting
    benchmark::DoNotOptimize(dynamics.InverseDynamics(q, qd, qdd));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_InverseDynamics);

void BM_MassMatrix(benchmark::State& state) {
  const LimbDynamics dynamics(LimbConfig{}, Load(7.0), 9.81);
  JointVector q = kHome;
  for (auto _ : state) {
    q[0] += 1e-9;
    benchmark::DoNotOptimize(dynamics.MassMatrix(q));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MassMatrix);

}  // namespace
}  // namespace sim2d
