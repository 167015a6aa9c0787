// How long the run figures take. By default from the synthetic run folder of
// tests/render/fixture.h (3 cycles × 40 points × 4 steps = 480 evaluation steps, 240 training
// attempts); with GAITLAB_BENCH_RUN_DIR=RUN_DIR from a real run folder (the quick start's:
// 3 logged cycles, 1,358 steps, 300 attempts). Each figure in all three formats and in each alone,
// then the video (per frame: drawing alone, and drawing with encoding).

#include <cstdlib>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "render/run_figures.h"
#include "render/run_records.h"
#include "render/video.h"

#include "tests/render/fixture.h"

namespace {

namespace fs = std::filesystem;

const std::string& RunDir() {
  static const std::string dir = [] {
    if (const char* given = std::getenv("GAITLAB_BENCH_RUN_DIR")) return std::string(given);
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

// Figures go to a folder of their own, never into the run folder measured.
std::string Out(const std::string& name) {
  static const fs::path dir = [] {
    const fs::path p = fs::temp_directory_path() / "gaitlab_render_bench_out";
    fs::create_directories(p);
    return p;
  }();
  return (dir / name).string();
}

// 0: every format; 1, 2, 3: PNG, SVG or PDF alone.
render::PlotStyle Style(int format) {
  render::PlotStyle s;
  if (format > 0) s.format = {std::vector<std::string>{"png", "svg", "pdf"}[format - 1]};
  return s;
}
void Formats(benchmark::internal::Benchmark* b) {
  b->ArgName("format")->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
}

void BM_ReadEvalCsv(benchmark::State& state) {
  const std::string path = RunDir() + "/eval.csv";
  for (auto _ : state) benchmark::DoNotOptimize(render::ReadEvalCsv(path));
}
BENCHMARK(BM_ReadEvalCsv)->Unit(benchmark::kMillisecond);

void BM_DrawTrajectory(benchmark::State& state) {
  const auto eval = render::ReadEvalCsv(RunDir() + "/eval.csv");
  const auto gait = render::ReadGaitCsv(RunDir() + "/gait.csv");
  const render::PlotStyle style = Style(static_cast<int>(state.range(0)));
  for (auto _ : state) render::DrawTrajectory(eval, gait, Out("trajectory"), style);
}
BENCHMARK(BM_DrawTrajectory)->Apply(Formats);

void BM_DrawTorque(benchmark::State& state) {
  const auto eval = render::ReadEvalCsv(RunDir() + "/eval.csv");
  const render::PlotStyle style = Style(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    render::DrawTorque(eval, Out("torque"), "Motor torques", {18, 18, 18}, style);
  }
}
BENCHMARK(BM_DrawTorque)->Apply(Formats);

void BM_DrawLearningCurve(benchmark::State& state) {
  const auto train = render::ReadTrainCsv(RunDir() + "/train.csv");
  const render::PlotStyle style = Style(static_cast<int>(state.range(0)));
  for (auto _ : state) render::DrawLearningCurve(train, 168, 20, Out("learning_curve"), style);
}
BENCHMARK(BM_DrawLearningCurve)->Apply(Formats);

// One frame at the video's size, drawn (and JPEG-encoded, as the live page asks for it).
void BM_RolloutFrame(benchmark::State& state) {
  const auto eval = render::ReadEvalCsv(RunDir() + "/eval.csv");
  const auto gait = render::ReadGaitCsv(RunDir() + "/gait.csv");
  const render::PlotStyle style;
  const render::RolloutView view = render::ComputeRolloutView(eval, gait, style);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(render::EncodeRolloutFrameJpeg(
        eval, gait, i, 0, view, style.video_width_px, style.video_height_px, 80, style));
    i = (i + 7) % eval.size();
  }
}
BENCHMARK(BM_RolloutFrame)->Unit(benchmark::kMillisecond);

// The whole video at the default size and rate (one frame per 4 steps). Reported per run; the
// frames counter says how many.
void BM_WriteRolloutVideo(benchmark::State& state) {
  const auto eval = render::ReadEvalCsv(RunDir() + "/eval.csv");
  const auto gait = render::ReadGaitCsv(RunDir() + "/gait.csv");
  const render::RunFigureOptions options;
  for (auto _ : state) {
    render::WriteRolloutVideo(eval, gait, Out("rollout.mp4"), options.video_every_n_steps, 0.01,
                              options.style);
  }
  state.counters["frames"] =
      double((eval.size() + options.video_every_n_steps - 1) / options.video_every_n_steps);
}
BENCHMARK(BM_WriteRolloutVideo)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
