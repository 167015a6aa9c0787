// Issue 24's adversary round through the real binary: each input gets a message that names its
// file and limit, exit 2, and no crash.

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/stat.h>

#include "tests/app/gaitlab_process.h"
#include "tests/app/real_rig.h"

namespace {

namespace fs = std::filesystem;
using gaitlab_test::Background;
using gaitlab_test::Gaitlab;
using gaitlab_test::Slurp;
using gaitlab_test::TempDir;
using gaitlab_test::WaitUntil;
using gaitlab_test::WriteText;

const fs::path kReference = fs::path(GAITLAB_SOURCE_DIR) / "assets/reference_run";

// Writes the tiny experiment into `dir` and returns its file name.
std::string TinyFile(const fs::path& dir) {
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  return "tiny.yaml";
}

// Runs `gaitlab ARGS` in `dir`: exit 2, `message` in stderr, no run folder written.
void ExpectConfigError(const fs::path& dir, const std::string& args, const std::string& message) {
  const auto r = Gaitlab(args, dir);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
  EXPECT_FALSE(fs::exists(dir / "runs")) << args << " wrote a run folder";
}

TEST(Adversary, YamlAliasCyclesAreRefusedInFilesSetValuesSweepsAndRunFolders) {
  const auto dir = TempDir("alias_cycle");
  const std::string cycle = "an alias (*NAME) inside the anchor (&NAME) it names";
  // A list and a mapping that contain themselves, at the top and under a key.
  WriteText(dir / "list.yaml", "x: &a [*a]\n");
  ExpectConfigError(dir, "run list.yaml --out runs", "list.yaml: the file has " + cycle);
  WriteText(dir / "map.yaml", "dqn: &m {lr: 0.1, again: *m}\n");
  ExpectConfigError(dir, "run map.yaml --out runs", cycle);
  WriteText(dir / "deep.yaml", "a: &a [1, [2, [3, {k: [*a]}]]]\n");
  ExpectConfigError(dir, "run deep.yaml --out runs", cycle);
  // A cycle under sweep: and in a --set value.
  WriteText(dir / "sweep.yaml", "sweep:\n  seed: &s [1, *s]\n");
  ExpectConfigError(dir, "run sweep.yaml --out runs", cycle);
  WriteText(dir / "plain.yaml", "seed: 1\n");
  ExpectConfigError(dir, "run plain.yaml --set 'actions.levels_rad_s=&a [*a]' --out runs",
                    "VALUE has " + cycle);
  ExpectConfigError(dir, "run plain.yaml --set 'dqn=&a {lr: *a}' --out runs", "VALUE has " + cycle);
  // Every command that reads an experiment: pose, emulate, and eval of a run whose config.yaml
  // holds one.
  ExpectConfigError(dir, "pose list.yaml --q-deg 10,20,30", cycle);
  ExpectConfigError(dir, "emulate list.yaml --bus udp:47999@127.0.0.1:47998", cycle);
  fs::copy(kReference, dir / "ref", fs::copy_options::recursive);
  WriteText(dir / "ref/config.yaml", gaitlab_test::Slurp(dir / "ref/config.yaml") + "x: &a [*a]\n");
  ExpectConfigError(dir, "eval ref --no-figures", "config.yaml: the file has " + cycle);
  ExpectConfigError(dir, "compare ref --by dqn.lr --no-figures --out cmp", "config.yaml: " + cycle);
  fs::remove_all(dir);
}

TEST(Adversary, YamlNestedTooDeepIsRefusedWithItsLimit) {
  const auto dir = TempDir("yaml_deep");
  // Nesting in the text, below yaml-cpp's own parser limit.
  WriteText(dir / "deep.yaml", "x: " + std::string(300, '[') + std::string(300, ']') + "\n");
  ExpectConfigError(dir, "run deep.yaml --out runs", "nested more than 64 deep (the limit)");
  // Nesting that only aliases build: each line nests the one before in 40 more levels.
  std::string chained = "a0: &a0 [1]\n";
  for (int i = 1; i <= 40; ++i) {
    chained += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " " + std::string(40, '[') +
               "*a" + std::to_string(i - 1) + std::string(40, ']') + "\n";
  }
  WriteText(dir / "chained.yaml", chained);
  ExpectConfigError(dir, "run chained.yaml --out runs", "nested more than 64 deep (the limit)");
  WriteText(dir / "plain.yaml", "seed: 1\n");
  ExpectConfigError(
      dir,
      "run plain.yaml --set 'x=" + std::string(100, '[') + std::string(100, ']') + "' --out runs",
      "VALUE has lists and mappings nested more than 64 deep");
  fs::remove_all(dir);
}

TEST(Adversary, RampsBelowBox2DsToleranceAreRefusedAndTheSmallestAllowedOnesBuild) {
  const auto dir = TempDir("tiny_ramp");
  // Below the declared minimum: a config error naming the key, in every command that builds a
  // limb, instead of Box2D's abort.
  for (const char* set : {"terrain.ramp_height_m=1e-6", "terrain.ramp_height_m=0.004",
                          "terrain.ramp_run_m=1e-9", "terrain.ramp_base_m=1e-4"}) {
    const std::string key = std::string(set).substr(0, std::string(set).find('='));
    ExpectConfigError(dir, std::string("pose --q-deg 50,-90,30 --set ") + set, "key '" + key + "'");
    ExpectConfigError(dir, "run " + TinyFile(dir) + " --out runs --set " + set,
                      "key '" + key + "'");
  }
  // At the minimum, and with the slopes' top corners closer than Box2D welds points: the ramp
  // builds and the limb settles.
  for (const char* sets : {"--set terrain.ramp_height_m=0.005 --set terrain.ramp_run_m=0.005 "
                           "--set terrain.ramp_base_m=0.01",
                           "--set terrain.ramp_height_m=0.005 --set terrain.ramp_run_m=0.005 "
                           "--set terrain.ramp_base_m=0.011",
                           "--set terrain.ramp_height_m=0.5 --set terrain.ramp_run_m=0.5 "
                           "--set terrain.ramp_base_m=1"}) {
    const auto r = Gaitlab(std::string("pose --q-deg 50,-90,30 ") + sets, dir);
    EXPECT_EQ(r.exit_code, 0) << sets << "\n" << r.err;
  }
  fs::remove_all(dir);
}

TEST(Adversary, RunFolderJsonNestedTooDeepOrBrokenIsNamedNotCrashed) {
  const auto dir = TempDir("deep_json");
  fs::copy(kReference, dir / "ref", fs::copy_options::recursive);
  const fs::path summary = dir / "ref/summary.json";
  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {std::string(100000, '[') + std::string(100000, ']'), "nested more than 32 deep"},
      {[] {
         std::string deep;
         for (int i = 0; i < 5000; ++i) deep += "{\"a\":";
         return deep + "1" + std::string(5000, '}');
       }(),
       "nested more than 32 deep"},
      {"{\"x\": " + std::string(33, '[') + std::string(33, ']') + "}", "nested more than 32 deep"},
      {"{\"tracking_rms_mm\": 1.0, ", "summary.json: not valid JSON"},
  };
  for (const Case& c : cases) {
    WriteText(summary, c.text);
    for (const std::string& command : {std::string("eval ref --no-figures --cycles 1"),
                                       std::string("compare ref --no-figures --out cmp")}) {
      const auto r = Gaitlab(command, dir);
      EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.err.substr(0, 2000);
      EXPECT_NE(r.err.find("summary.json: "), std::string::npos) << r.err.substr(0, 2000);
      EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err.substr(0, 2000);
      EXPECT_LT(r.err.size(), 4096u);
    }
    EXPECT_EQ(gaitlab_test::Slurp(summary), c.text) << "a refused eval rewrote summary.json";
  }
  // Nesting within the limit reads.
  WriteText(summary, gaitlab_test::Slurp(kReference / "summary.json"));
  WriteText(dir / "ref/summary.json",
            "{\"x\": " + std::string(30, '[') + std::string(30, ']') + ", " +
                gaitlab_test::Slurp(kReference / "summary.json").substr(1));
  const auto ok = Gaitlab("eval ref --no-figures --cycles 1", dir);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  fs::remove_all(dir);
}

// The files of a run folder that a refused command must leave as they were.
std::string RunFiles(const fs::path& run) {
  return Slurp(run / "config.yaml") + Slurp(run / "train.csv") + Slurp(run / "summary.json") +
         Slurp(run / "log.txt");
}

TEST(Adversary, ARunIntoAFolderThatHoldsARunIsRefusedWithoutForceAndLocked) {
  const auto dir = TempDir("run_over");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  ASSERT_EQ(Gaitlab("run tiny.yaml --out runs", dir).exit_code, 0);
  const std::string before = RunFiles(dir / "runs/tiny");
  auto again = Gaitlab("run tiny.yaml --out runs --set dqn.lr=0.01", dir);
  EXPECT_EQ(again.exit_code, 2) << again.err;
  EXPECT_NE(again.err.find("runs/tiny holds a run already: give --resume to continue it, --force"),
            std::string::npos)
      << again.err;
  EXPECT_EQ(RunFiles(dir / "runs/tiny"), before) << "the refused run wrote into the folder";
  // A sweep over folders that hold runs is refused as a whole, before any run starts.
  WriteText(dir / "sweep.yaml",
            std::string(gaitlab_test::kTinyExperiment) + "sweep:\n  seed: [1, 2]\n");
  ASSERT_EQ(Gaitlab("run sweep.yaml --out runs --jobs 2", dir).exit_code, 0);
  const std::string sweep_before = RunFiles(dir / "runs/tiny/seed=1");
  again = Gaitlab("run sweep.yaml --out runs --jobs 2", dir);
  EXPECT_EQ(again.exit_code, 2) << again.err;
  EXPECT_NE(again.err.find("holds a run already"), std::string::npos) << again.err;
  EXPECT_EQ(RunFiles(dir / "runs/tiny/seed=1"), sweep_before);
  // --force writes over it.
  again = Gaitlab("run tiny.yaml --out runs --force --set train.max_attempts=6", dir);
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(gaitlab_test::ReadCsv(dir / "runs/tiny/train.csv").rows.size(), 6u);

  // Two at once into a fresh folder: one writes, the other is refused (it finds the folder locked,
  // or holding the first one's run), and the run that went through is whole.
  const std::string long_run = "run tiny.yaml --out two --set train.max_attempts=40";
  Background first(long_run, dir, dir / "first.out", dir / "first.err");
  Background second(long_run, dir, dir / "second.out", dir / "second.err");
  const int a = first.Wait(), b = second.Wait();
  EXPECT_TRUE((a == 0) != (b == 0)) << "exit codes " << a << " and " << b << "\n"
                                    << Slurp(dir / "first.err") << Slurp(dir / "second.err");
  const std::string refused = Slurp(dir / (a == 0 ? "second.err" : "first.err"));
  EXPECT_TRUE(refused.find("another gaitlab is writing this run folder") != std::string::npos ||
              refused.find("holds a run already") != std::string::npos)
      << refused;
  EXPECT_EQ(gaitlab_test::ReadCsv(dir / "two/tiny/train.csv").rows.size(), 40u);
  // A killed writer's temporaries are removed by the next one, under the lock.
  WriteText(dir / "runs/tiny/.last.tmp999999.ckpt", "half a checkpoint");
  WriteText(dir / "runs/tiny/.summary.tmp12.json", "{");
  again = Gaitlab("eval runs/tiny --no-figures --cycles 1", dir);
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_FALSE(fs::exists(dir / "runs/tiny/.last.tmp999999.ckpt"));
  EXPECT_FALSE(fs::exists(dir / "runs/tiny/.summary.tmp12.json"));
  fs::remove_all(dir);
}

TEST(Adversary, AResumeOfAnotherRunIsRefusedWithExitTwoAndRewritesNothing) {
  const auto dir = TempDir("resume_other");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  ASSERT_EQ(Gaitlab("run tiny.yaml --out runs", dir).exit_code, 0);
  const std::string before = RunFiles(dir / "runs/tiny");
  // Other learner keys, and another experiment of the same name.
  WriteText(dir / "other.yaml", std::string(gaitlab_test::kTinyExperiment) +
                                    "limb: {link_length_m: [0.21, 0.2, 0.08]}\n");
  struct Case {
    std::string args, key;
  };
  for (const Case& c :
       {Case{"tiny.yaml --set dqn.lr=0.01", "dqn.lr 0.001 then, 0.01 now"},
        Case{"tiny.yaml --set dqn.hidden=[32,32]", "dqn.hidden"},
        Case{"tiny.yaml --seed 7", "seed"}, Case{"other.yaml", "limb.link_length_m"}}) {
    const auto r = Gaitlab("run " + c.args + " --out runs --resume", dir);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find("records another run; these keys differ"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.key), std::string::npos) << r.err;
    EXPECT_EQ(RunFiles(dir / "runs/tiny"), before) << c.args << ": the refused resume wrote";
  }
  // The budget may grow.
  const auto more = Gaitlab("run tiny.yaml --out runs --resume --set train.max_attempts=14", dir);
  EXPECT_EQ(more.exit_code, 0) << more.err;
  EXPECT_EQ(gaitlab_test::ReadCsv(dir / "runs/tiny/train.csv").rows.size(), 14u);
  fs::remove_all(dir);
}

TEST(Adversary, SigintDuringTheFinalEvaluationEndsTheRun) {
  const auto dir = TempDir("sigint_eval");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  // A final evaluation far longer than the test waits.
  Background run("run tiny.yaml --out runs --set eval.cycles=100000", dir, dir / "out",
                 dir / "err");
  ASSERT_TRUE(WaitUntil([&] {
    return Slurp(dir / "err").find("trained 12 attempts") != std::string::npos || !run.running();
  })) << Slurp(dir / "err");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // into the evaluation
  run.Signal(SIGINT);
  const auto signalled = std::chrono::steady_clock::now();
  EXPECT_TRUE(WaitUntil([&] { return !run.running(); }, std::chrono::seconds(20)));
  EXPECT_EQ(run.Wait(), 1) << Slurp(dir / "err");
  EXPECT_LT(std::chrono::steady_clock::now() - signalled, std::chrono::seconds(20));
  EXPECT_NE(Slurp(dir / "err").find("interrupted during the final evaluation"), std::string::npos)
      << Slurp(dir / "err");
  EXPECT_TRUE(fs::exists(dir / "runs/tiny/policy.ckpt"));
  EXPECT_FALSE(fs::exists(dir / "runs/tiny/summary.json")) << "no summary of half an evaluation";
  fs::remove_all(dir);
}

// Item 11 of #24, the figures' half: a stop during the figures waited for them (the video of a
// long evaluation: 36 s after SIGINT on main). The drawing stops at the next frame, summary.json
// says which figure was cut short, the video is not left half written, and the run exits 1.
TEST(Adversary, SigintDuringTheFiguresStopsThemAtOnce) {
  const auto dir = TempDir("sigint_figures");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  Background run(
      "run tiny.yaml --out runs --set output.figures=true --set eval.cycles=20 --set "
      "render.video_every_n_steps=1",
      dir, dir / "out", dir / "err");
  ASSERT_TRUE(WaitUntil([&] {
    return Slurp(dir / "err").find("evaluation over 20 cycles") != std::string::npos ||
           !run.running();
  })) << Slurp(dir / "err");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // into the figures
  ASSERT_TRUE(run.running()) << Slurp(dir / "err");
  run.Signal(SIGINT);
  const auto signalled = std::chrono::steady_clock::now();
  EXPECT_EQ(run.Wait(), 1) << Slurp(dir / "err");
  EXPECT_LT(std::chrono::steady_clock::now() - signalled, std::chrono::seconds(10));
  const std::string err = Slurp(dir / "err");
  EXPECT_NE(err.find("interrupted during the figures"), std::string::npos) << err;
  EXPECT_EQ(err.find("figures in "), std::string::npos) << err;
  const nlohmann::json summary = nlohmann::json::parse(Slurp(dir / "runs/tiny/summary.json"));
  ASSERT_TRUE(summary.contains("figures_interrupted")) << summary.dump(2);
  EXPECT_NE(summary["figures_interrupted"].get<std::string>().find("stopped"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "runs/tiny/figures/rollout.mp4"));
  EXPECT_FALSE(fs::exists(dir / "runs/tiny/figures/rollout.avi"));
  fs::remove_all(dir);
}

// Item 12 of #24, the render half: in-range render sizes that leave a panel too small for its
// text failed after the whole training (exit 1, the figures not drawn). They are refused at load
// (exit 2, the keys named), before anything is trained or written; the same keys with figures off
// run.
TEST(Adversary, RenderSizesThatLeaveAPanelTooSmallAreRefusedBeforeTraining) {
  const auto dir = TempDir("panel_too_small");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  for (const char* sizes : {"--set render.width_mm=40 --set render.font_size_pt=24",
                            "--set render.panel_height_mm=15 --set render.label_font_size_pt=24",
                            "--set render.width_mm=40 --set render.padding_pt=30"}) {
    SCOPED_TRACE(sizes);
    const auto r = Gaitlab(
        std::string(
            "run tiny.yaml --out runs --set output.figures=true --set render.video=false ") +
            sizes,
        dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("render.width_mm = "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("do not fit together"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("too small for its text"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "runs/tiny")) << "nothing is written";
  }
  // A sweep member that sets them is refused too, naming the member.
  WriteText(dir / "sweep.yaml",
            std::string(gaitlab_test::kTinyExperiment) + "sweep:\n  render.width_mm: [85, 40]\n");
  const auto sweep = Gaitlab(
      "run sweep.yaml --out runs --print-runs --set output.figures=true --set "
      "render.font_size_pt=10",
      dir);
  EXPECT_EQ(sweep.exit_code, 2) << sweep.err;
  EXPECT_NE(sweep.err.find("sweep member '"), std::string::npos) << sweep.err;
  EXPECT_NE(sweep.err.find("render.width_mm = 40"), std::string::npos) << sweep.err;
  const auto off = Gaitlab(
      "run tiny.yaml --out runs --set render.width_mm=40 --set render.font_size_pt=24", dir);
  EXPECT_EQ(off.exit_code, 0) << off.err;
  fs::remove_all(dir);
}

TEST(Adversary, KillNineLeavesTrainCsvNeverAheadOfLastCkpt) {
  const auto dir = TempDir("kill9");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  // A checkpoint every attempt, with the replay memory (a slow write): kill -9 as soon as
  // train.csv changes, many times over.
  const std::string args =
      "run tiny.yaml --out runs --set train.max_attempts=400 --set "
      "train.checkpoint_every_attempts=1 "
      "--set train.checkpoint_replay=true --set train.eval_every_attempts=0";
  for (int round = 0; round < 4; ++round) {
    const fs::path train = dir / "runs/tiny/train.csv";
    const auto mtime = [&] {
      struct stat st {};
      return ::stat(train.c_str(), &st) == 0 ? st.st_mtim.tv_nsec + st.st_mtim.tv_sec * 1000000000LL
                                             : 0LL;
    };
    const long long seen = mtime();
    Background run(args + (round == 0 ? "" : " --resume"), dir, dir / "out", dir / "err");
    while (run.running() && mtime() == seen)
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    run.Signal(SIGKILL);
    run.Wait();
    const std::size_t rows = gaitlab_test::ReadCsv(train).rows.size();
    // What last.ckpt holds: a resume says where it starts.
    const auto resumed = Gaitlab(args + " --resume --set train.max_attempts=0", dir);
    std::smatch at;
    const std::string log = resumed.err;
    ASSERT_TRUE(std::regex_search(log, at, std::regex("at attempt ([0-9]+)"))) << log;
    EXPECT_LE(rows, std::stoul(at[1])) << "train.csv ahead of last.ckpt in round " << round;
  }
  fs::remove_all(dir);
}

TEST(Adversary, SuiteConditionsRefuseKeysThatDoNothingAndStatesThatDoNotFit) {
  const auto dir = TempDir("suite_keys");
  struct Case {
    std::string condition, message;
  };
  const Case cases[] = {
      {"{name: other}", "'name' belongs to the experiment, not to a condition"},
      {"{description: x}", "'description' belongs to the experiment"},
      {"{seed: 4}", "seed does nothing in a condition"},
      {"{eval: {cycles: 3}}", "eval.cycles does nothing in a condition"},
      {"{output: {figures: true}}", "output.figures does nothing"},
      {"{policy_from: runs/x}", "policy_from does nothing"},
      {"{controller: ik}", "controller does nothing"},
      {"{dqn: {lr: 0.1}}", "dqn.lr does nothing"},
      {"{state: {include_velocities: true}}", "a condition keeps state.*"},
      {"{actions: {levels_rad_s: [-0.3, 0.3]}}", "a condition keeps state.*"},
  };
  // The tiny experiment with a suite of one condition.
  const auto with_suite = [](const std::string& condition) {
    std::string yaml = gaitlab_test::kTinyExperiment;
    const std::string eval = "eval: {cycles: 2}\n";
    return yaml.replace(yaml.find(eval), eval.size(),
                        "eval:\n  cycles: 2\n  suite:\n    " + condition + "\n");
  };
  for (const Case& c : cases) {
    WriteText(dir / "suite.yaml", with_suite("odd: " + c.condition));
    ExpectConfigError(dir, "run suite.yaml --out runs", c.message);
    const auto r = Gaitlab("run suite.yaml --out runs", dir);
    EXPECT_EQ(r.err.find("did you mean 'name'"), std::string::npos) << r.err;
  }
  // A condition of keys that act on an evaluation loads.
  WriteText(dir / "good.yaml", with_suite("heavy: {load: {mass_kg: 5}}"));
  const auto ok = Gaitlab("run good.yaml --out runs --set eval.run_suite=true", dir);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  fs::remove_all(dir);
}

TEST(Adversary, MistakesOfTheCommandLineAreOneLineWithTheFlagNamed) {
  const auto dir = TempDir("cli_habits");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  struct Case {
    std::string args, line;
  };
  const Case cases[] = {
      {"run tiny.yaml --seeds 3",
       "error: gaitlab run: unknown flag '--seeds' (did you mean '--seed'?); see gaitlab run "
       "--help"},
      {"compare . --metrc", "unknown flag '--metrc' (did you mean '--metric'?)"},
      {"run tiny.yaml --frobnicate", "error: gaitlab run: unknown flag '--frobnicate'; see"},
      {"real runs/nope --bus udp:1@127.0.0.1:2", "error: gaitlab real: run_dir: "},
      {"run --live tiny.yaml", "put --live after the experiment"},
  };
  for (const Case& c : cases) {
    const auto r = Gaitlab(c.args, dir);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.line), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("Usage:"), std::string::npos) << c.args << ": the help is for --help";
    EXPECT_EQ(r.err.find("ValidationError"), std::string::npos) << r.err;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << "\n" << r.err;
  }
  EXPECT_NE(Gaitlab("run --help", dir).out.find("--force"), std::string::npos);
  // eval of a folder that is not a run says so, and what a run folder holds.
  fs::create_directories(dir / "notarun");
  const auto r = Gaitlab("eval notarun", dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("notarun is not a run folder: a run folder holds config.yaml"),
            std::string::npos)
      << r.err;
  fs::remove_all(dir);
}

TEST(Adversary, AnErrorAfterTheLogOpensIsInLogTxt) {
  const auto dir = TempDir("disk_full");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  // A file size limit of 32 KiB stands in for a full disk: the checkpoints (the network and its
  // optimiser, some 100 KB) cannot be written; log.txt stays small enough to be.
  const std::string limited =
      "sh -c \"trap '' XFSZ; ulimit -f 64; exec '" GAITLAB_BIN "' run tiny.yaml --out runs\"";
  const int status = std::system(("cd '" + dir.string() + "' && " + limited + " 2>err").c_str());
  EXPECT_NE(status, 0);
  const std::string log = Slurp(dir / "runs/tiny/log.txt");
  EXPECT_NE(log.find("[error] error: "), std::string::npos) << log << Slurp(dir / "err");
  EXPECT_NE(log.find(".ckpt"), std::string::npos) << log;
  fs::remove_all(dir);
}

TEST(Adversary, ASecondRealRunOfAFolderKeepsTheFirst) {
  const auto dir = TempDir("real_again");
  fs::copy(kReference, dir / "run", fs::copy_options::recursive);
  gaitlab_test::Emulator emulator =
      gaitlab_test::StartEmulator(kReference / "config.yaml", dir, "", dir / "emulator.log");
  const std::string real =
      "real run --cycles 1 --set output.figures=false --set "
      "real.stale_periods=20 --set real.drive_watchdog_s=0.5 --bus " +
      emulator.LimbBus();
  const auto first = Gaitlab(real, dir);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const std::string first_summary = Slurp(dir / "run/real/summary.json");
  const std::string first_log = Slurp(dir / "run/real/can.log");
  const auto second = Gaitlab(real, dir);
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(Slurp(dir / "run/real/summary.json"), first_summary) << "the first run was rewritten";
  EXPECT_EQ(Slurp(dir / "run/real/can.log"), first_log);
  EXPECT_TRUE(fs::exists(dir / "run/real-2/summary.json"));
  EXPECT_TRUE(fs::exists(dir / "run/real-2/can.log"));
  EXPECT_NE(second.err.find("run/real-2"), std::string::npos) << second.err;
  // Both are run folders that compare reads; an --out that holds a run is refused.
  const auto table = Gaitlab("compare run/real run/real-2 --no-figures --out cmp", dir);
  EXPECT_EQ(table.exit_code, 0) << table.err;
  const auto taken = Gaitlab(real + " --out run/real", dir);
  EXPECT_EQ(taken.exit_code, 2) << taken.err;
  EXPECT_NE(taken.err.find("holds a run already"), std::string::npos) << taken.err;
  // can.log says which way each frame went: the limb sends to the motors' ids and receives on
  // the master's id 0; the emulator's log sees the same frames the other way round.
  EXPECT_EQ(emulator.Stop(), 0);
  for (const auto& [log, master_is_received] :
       {std::pair{dir / "run/real/can.log", true}, std::pair{dir / "emulator.log", false}}) {
    const hw::testing::CandumpFile file = hw::testing::ReadCandumpFile(log);
    EXPECT_TRUE(file.bad.empty()) << log << ": " << file.bad.front();
    ASSERT_FALSE(file.lines.empty()) << log;
    for (const hw::testing::CandumpLine& line : file.lines) {
      ASSERT_TRUE(line.direction.has_value()) << log;
      const bool received = *line.direction == hw::FrameDirection::kReceived;
      EXPECT_EQ(received, (line.frame.can_id() == 0) == master_is_received) << log;
    }
  }
  fs::remove_all(dir);
}

}  // namespace
