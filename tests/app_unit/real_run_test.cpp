// `gaitlab real`'s steps (app/lab/real_run.h) driven one by one in this process, on a dry run: the
// reference policy drives motors emulated on the simulated limb, and each step leaves the run
// folder and the limb where the next one expects them.

#include "app/lab/real_run.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "hw/can_limb.h"
#include "hw/stop_signal.h"

namespace app::lab {
namespace {

namespace fs = std::filesystem;

const fs::path kReference = fs::path(GAITLAB_SOURCE_DIR) / "assets/reference_run";

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return nlohmann::json::parse(text.str());
}

// A copy of the reference run, and a dry run of it whose frames go nowhere.
struct DryRun {
  explicit DryRun(const std::string& name)
      : dir(fs::path(::testing::TempDir()) / name), null_fd(open("/dev/null", O_WRONLY)) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    fs::copy(kReference, dir / "run", fs::copy_options::recursive);
    options.run_dir = (dir / "run").string();
    options.dry_run = true;
    options.bus = "socketcan:can0";  // unused by a dry run but for the frame log's interface
    // These tests drive the steps, not the loop's timing: a loaded machine's late wake-ups must
    // not stop the limb for stale feedback or a late step here (CanLimb's own tests judge that).
    options.sets = {"output.figures=false", "real.stale_periods=20", "real.drive_watchdog_s=0.5"};
    io.dry_run_frames_fd = null_fd;
    hw::ClearStopRequest();
  }
  ~DryRun() {
    hw::ClearStopRequest();
    close(null_fd);
    fs::remove_all(dir);
  }
  fs::path out() const { return dir / "run/real"; }

  fs::path dir;
  int null_fd;
  RealOptions options;
  RealRunIo io;
};

TEST(RealRunTest, EachStepLeavesTheRunWhereTheNextExpectsIt) {
  DryRun dry("real_run_steps");
  RealRun run(dry.options, dry.io);
  // Refusable input is checked; nothing is written yet.
  EXPECT_FALSE(fs::exists(dry.out()));

  run.BuildBusStack();
  EXPECT_TRUE(fs::exists(dry.out() / "config.yaml"));
  EXPECT_TRUE(fs::exists(dry.out() / "can.log"));
  EXPECT_EQ(run.limb().lifecycle(), hw::LimbLifecycle::kUnconfigured);

  run.Start();
  EXPECT_EQ(run.limb().lifecycle(), hw::LimbLifecycle::kEnabled);
  EXPECT_FALSE(run.stop().has_value());

  run.RunCycles();
  ASSERT_FALSE(run.stop().has_value()) << run.stop()->what();
  ASSERT_TRUE(run.metrics().has_value());
  EXPECT_EQ(run.metrics()->cycles, 1);
  // The limb stopped as the last cycle ended, before any file was written after it.
  EXPECT_EQ(run.limb().lifecycle(), hw::LimbLifecycle::kStopped);
  EXPECT_TRUE(fs::exists(dry.out() / "eval.csv"));
  EXPECT_FALSE(fs::exists(dry.out() / "summary.json"));

  run.WriteSummary();
  const nlohmann::json summary = ReadJson(dry.out() / "summary.json");
  // The evaluation's part and the limb's, in the one file written.
  EXPECT_EQ(summary["eval_cycles"], 1);
  EXPECT_EQ(summary["completion_rate"].get<double>(), run.metrics()->completion_rate);
  EXPECT_EQ(summary["dry_run"], true);
  EXPECT_EQ(summary["loop_jitter_ms"]["count"].get<long long>(),
            static_cast<long long>(run.limb().timing().jitter_samples_s().size()));
  EXPECT_EQ(summary["motor_temperature_max_c"], nlohmann::json({30, 30, 30}));
  EXPECT_FALSE(summary.contains("stopped"));
  // The loop's own gaps between commands; each motor's first reply; the dry run's emulator: its
  // longest lag and what it ran under.
  EXPECT_GT(summary["command_gap_ms"]["max"].get<double>(), 0.0);
  EXPECT_EQ(summary["first_reply_latency_ms"].size(), 3u);
  EXPECT_GE(summary["emulator"]["longest_lag_ms"].get<double>(), 0.0);
  EXPECT_FALSE(summary["emulator"]["scheduling"].get<std::string>().empty());

  EXPECT_EQ(run.Finish(), 0);
}

// A stop during the cycles is kept by the step, not thrown: the summary records it once. Raised by
// hand (as STOP on the page and q do), with no signal behind it, it is a stop on request: exit 3.
TEST(RealRunTest, AStopDuringTheCyclesIsKeptAndSummarised) {
  DryRun dry("real_run_stop");
  dry.options.cycles = 3;
  RealRun run(dry.options, dry.io);
  run.BuildBusStack();
  run.Start();
  std::thread requester([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    hw::StopRequested().store(true);
  });
  run.RunCycles();
  requester.join();
  ASSERT_TRUE(run.stop().has_value());
  EXPECT_EQ(run.stop()->cause(), hw::StopCause::kStopRequest);
  EXPECT_EQ(run.limb().lifecycle(), hw::LimbLifecycle::kStopped);
  EXPECT_FALSE(run.metrics().has_value());
  run.RunCycles();  // after a stop: nothing
  run.WriteSummary();
  const nlohmann::json summary = ReadJson(dry.out() / "summary.json");
  EXPECT_EQ(summary["stopped"]["cause"], "stop request");
  EXPECT_TRUE(summary["stopped"]["joint"].is_null());
  EXPECT_TRUE(summary.contains("loop_jitter_ms"));
  EXPECT_EQ(summary["completed_cycles"], 0);
  EXPECT_EQ(summary["stopped"]["on_request"], true);
  EXPECT_EQ(run.Finish(), kExitStoppedOnRequest);
}

// Under --step each line on the step descriptor releases one control step, and the reader ends
// with the run although its input stays open.
TEST(RealRunTest, StepLinesReleaseStepsAndTheReaderEndsWithTheRun) {
  DryRun dry("real_run_step_lines");
  int lines[2];
  ASSERT_EQ(pipe(lines), 0);
  dry.options.step = true;
  dry.io.step_lines_fd = lines[0];
  const auto ended = [&] {
    RealRun run(dry.options, dry.io);
    run.BuildBusStack();
    run.Start();
    std::thread enter([&] {
      // Homing runs before the first step; then five presses of Enter, then a stop request.
      std::this_thread::sleep_for(std::chrono::seconds(3));
      for (int i = 0; i < 5; ++i) {
        EXPECT_EQ(write(lines[1], "\n", 1), 1);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      hw::StopRequested().store(true);
    });
    run.RunCycles();
    enter.join();
    EXPECT_TRUE(run.stop().has_value());
    if (run.stop()) {
      EXPECT_EQ(run.stop()->cause(), hw::StopCause::kStopRequest);
    }
    run.WriteSummary();
    const nlohmann::json summary = ReadJson(dry.out() / "summary.json");
    // Each press released one step; the step the stop came in holds, unreleased.
    EXPECT_GE(summary["eval_steps"].get<long long>(), 1);
    EXPECT_LE(summary["eval_steps"].get<long long>(), 5);
    return std::chrono::steady_clock::now();
  }();
  // The run's end joined the reader at once (it polls), with the pipe's write end still open.
  EXPECT_LT(std::chrono::steady_clock::now() - ended, std::chrono::seconds(1));
  close(lines[0]);
  close(lines[1]);
}

}  // namespace
}  // namespace app::lab
