// How long the run figures take, from the synthetic run folder of tests/render/fixture.h
// (3 cycles × 40 points × 4 steps = 480 evaluation steps, 240 training attempts).

#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "render/run_figures.h"
#include "render/run_records.h"
#include "render/video.h"

#include "tests/render/fixture.h"

namespace {

namespace fs = std::filesystem;

const std::string& FixtureDir() {
  static const std::string dir = [] {
    const fs::path p = fs::temp_directory_path() / "gaitlab_render_bench";
    fs::remove_all(p);
    render_test::FixtureOptions o;
    o.cycles = 3;
    o.ramp = true;
    render_test::WriteFixtureRun(p.string(), o);
    return p.string();
  }();
  return dir;
}

void BM_ReadEvalCsv(benchmark::State& state) {
  const std::string path = FixtureDir() + "/eval.csv";
  for (auto _ : state) benchmark::DoNotOptimize(render::ReadEvalCsv(path));
}
BENCHMARK(BM_ReadEvalCsv)->Unit(benchmark::kMillisecond);

void BM_DrawTrajectory(benchmark::State& state) {
  const auto eval = render::ReadEvalCsv(FixtureDir() + "/eval.csv");
  const auto gait = render::ReadGaitCsv(FixtureDir() + "/gait.csv");
  for (auto _ : state) render::DrawTrajectory(eval, gait, FixtureDir() + "/figures/trajectory.png");
}
BENCHMARK(BM_DrawTrajectory)->Unit(benchmark::kMillisecond);

void BM_DrawTorque(benchmark::State& state) {
  const auto eval = render::ReadEvalCsv(FixtureDir() + "/eval.csv");
  for (auto _ : state) render::DrawTorque(eval, FixtureDir() + "/figures/torque.png");
}
BENCHMARK(BM_DrawTorque)->Unit(benchmark::kMillisecond);

void BM_DrawLearningCurve(benchmark::State& state) {
  const auto train = render::ReadTrainCsv(FixtureDir() + "/train.csv");
  for (auto _ : state) {
    render::DrawLearningCurve(train, 168, 20, FixtureDir() + "/figures/learning_curve.png");
  }
}
BENCHMARK(BM_DrawLearningCurve)->Unit(benchmark::kMillisecond);

// The video at the default 1280×720, one frame per 2 steps: 240 frames. Reported per frame.
void BM_WriteRolloutVideo(benchmark::State& state) {
  const auto eval = render::ReadEvalCsv(FixtureDir() + "/eval.csv");
  const auto gait = render::ReadGaitCsv(FixtureDir() + "/gait.csv");
  for (auto _ : state) {
    render::WriteRolloutVideo(eval, gait, FixtureDir() + "/figures/rollout.mp4", 2, 0.01);
  }
  state.counters["frames"] = double(eval.size() / 2);
}
BENCHMARK(BM_WriteRolloutVideo)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
