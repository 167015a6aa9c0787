// gaitlab run / eval / compare end to end, on tiny budgets.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/app/gaitlab_process.h"

namespace {

namespace fs = std::filesystem;
using gaitlab_test::Csv;
using gaitlab_test::Gaitlab;
using gaitlab_test::ReadCsv;
using gaitlab_test::Slurp;
using gaitlab_test::TempDir;
using gaitlab_test::TrainRowsWithoutWall;
using gaitlab_test::WriteText;

nlohmann::json Summary(const fs::path& run) {
  return nlohmann::json::parse(Slurp(run / "summary.json"));
}

/// The numbers of a summary that do not depend on the wall clock.
nlohmann::json Deterministic(nlohmann::json j) {
  for (const char* k : {"train_wall_s", "train_steps_per_s"}) j.erase(k);
  return j;
}

const std::vector<std::string> kRewardColumns{
    "reward_reach",          "reward_progress", "reward_step",      "reward_fail",
    "reward_torque_balance", "reward_path",     "reward_foot_angle"};

TEST(Run, SmokeWritesTheRunFolderAndEveryMetric) {
  const auto dir = TempDir("smoke");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  const auto r = Gaitlab(
      "run tiny.yaml --out runs --set output.figures=true --set render.video_every_n_steps=10",
      dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path run = dir / "runs/tiny";
  for (const char* f : {"config.yaml", "log.txt", "train.csv", "eval.csv", "gait.csv",
                        "summary.json", "policy.ckpt", "last.ckpt", "figures/trajectory.png",
                        "figures/torque.png", "figures/learning_curve.png"}) {
    EXPECT_TRUE(fs::exists(run / f)) << f;
  }
  EXPECT_TRUE(fs::exists(run / "figures/rollout.mp4") || fs::exists(run / "figures/rollout.avi"));
  // The torque figure says where the evaluation ran and names the motors' limit at the joints.
  const std::string torque_svg = Slurp(run / "figures/torque.svg");
  EXPECT_NE(torque_svg.find("Motor torques: tiny, simulation"), std::string::npos);
  EXPECT_NE(torque_svg.find("18 N\u00B7m"), std::string::npos);
  const auto s = Summary(run);
  for (const char* k : {"tracking_rms_mm", "tracking_max_mm", "completion_rate", "torque_diff_nm",
                        "torque_diff_pairs_nm", "cycles_to_converge", "train_cycles", "train_steps",
                        "train_wall_s", "train_steps_per_s", "steps_per_cycle", "cycle_time_s"}) {
    EXPECT_TRUE(s.contains(k)) << k;
  }
  EXPECT_EQ(s["train_cycles"].get<int>(), 12);
  EXPECT_EQ(s["torque_diff_pairs_nm"].size(), 3u);
  EXPECT_GE(s["completion_rate"].get<double>(), 0.0);
  EXPECT_LE(s["completion_rate"].get<double>(), 1.0);
  EXPECT_GT(s["train_steps"].get<long long>(), 12);
  // train.csv holds one row per attempt; the config written is the resolved one.
  const std::string train = Slurp(run / "train.csv");
  EXPECT_EQ(std::count(train.begin(), train.end(), '\n'), 13);
  EXPECT_NE(Slurp(run / "config.yaml").find("mass_kg: 3"), std::string::npos);
  // The reward's terms close both tables: per attempt their sums make up the return (written
  // with 9 digits each), the step cost (reward.step, -0.1 by default) is paid on every step, and
  // a failure's cost falls on the step that failed.
  const Csv attempts = ReadCsv(run / "train.csv");
  ASSERT_GE(attempts.header.size(), kRewardColumns.size());
  EXPECT_EQ(std::vector<std::string>(attempts.header.end() - kRewardColumns.size(),
                                     attempts.header.end()),
            kRewardColumns);
  for (std::size_t i = 0; i < attempts.rows.size(); ++i) {
    double sum = 0.0;
    for (const std::string& c : kRewardColumns) sum += attempts.Number(i, c);
    const double ret = attempts.Number(i, "return");
    EXPECT_NEAR(sum, ret, 1e-7 * (1.0 + std::abs(ret))) << "attempt " << i + 1;
    EXPECT_NEAR(attempts.Number(i, "reward_step"), -0.1 * attempts.Number(i, "steps"), 1e-6);
  }
  // The greedy evaluations (after attempts 6 and 12: train.eval_every_attempts) leave their
  // completion and tracking rms in their attempt's row, and nan elsewhere.
  for (std::size_t i = 0; i < attempts.rows.size(); ++i) {
    const bool evaluated = (i + 1) % 6 == 0;
    EXPECT_EQ(std::isnan(attempts.Number(i, "eval_completion")), !evaluated) << "attempt " << i + 1;
    EXPECT_EQ(std::isnan(attempts.Number(i, "eval_rms_mm")), !evaluated) << "attempt " << i + 1;
    if (evaluated) {
      EXPECT_GT(attempts.Number(i, "eval_rms_mm"), 0.0) << "attempt " << i + 1;
    }
  }
  const Csv steps = ReadCsv(run / "eval.csv");
  EXPECT_EQ(
      std::vector<std::string>(steps.header.end() - kRewardColumns.size(), steps.header.end()),
      kRewardColumns);
  ASSERT_FALSE(steps.rows.empty());
  for (std::size_t i = 0; i < steps.rows.size(); ++i) {
    EXPECT_EQ(steps.Number(i, "reward_step"), -0.1) << "step " << i;
    const bool failed = steps.Cell(i, "fail_cause") != "none";
    EXPECT_EQ(steps.Number(i, "reward_fail") != 0.0, failed) << "step " << i;
  }
  // No temporary file is left behind.
  for (const auto& e : fs::recursive_directory_iterator(run)) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  }
  fs::remove_all(dir);
}

TEST(Run, SameSeedSameNumbersAndEvalReproducesThem) {
  const auto dir = TempDir("determinism");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  ASSERT_EQ(Gaitlab("run tiny.yaml --out a", dir).exit_code, 0);
  ASSERT_EQ(Gaitlab("run tiny.yaml --out b", dir).exit_code, 0);
  EXPECT_EQ(Deterministic(Summary(dir / "a/tiny")), Deterministic(Summary(dir / "b/tiny")));
  EXPECT_EQ(Slurp(dir / "a/tiny/eval.csv"), Slurp(dir / "b/tiny/eval.csv"));
  // Another seed trains differently.
  ASSERT_EQ(Gaitlab("run tiny.yaml --out c --seed 7", dir).exit_code, 0);
  EXPECT_NE(TrainRowsWithoutWall(dir / "a/tiny"), TrainRowsWithoutWall(dir / "c/tiny"));

  // gaitlab eval on the run folder gives the evaluation numbers of summary.json again.
  const auto before = Summary(dir / "a/tiny");
  const auto eval = Gaitlab("eval a/tiny", dir);
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_EQ(Deterministic(Summary(dir / "a/tiny")), Deterministic(before));
  fs::remove_all(dir);
}

TEST(Run, ResumeContinuesExactly) {
  const auto dir = TempDir("resume");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  ASSERT_EQ(Gaitlab("run tiny.yaml --out whole", dir).exit_code, 0);
  // Stopped at the checkpoint after 6 attempts, then resumed to 12.
  ASSERT_EQ(Gaitlab("run tiny.yaml --out parts --set train.max_attempts=6", dir).exit_code, 0);
  const auto resumed = Gaitlab("run tiny.yaml --out parts --resume", dir);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(TrainRowsWithoutWall(dir / "whole/tiny"), TrainRowsWithoutWall(dir / "parts/tiny"));
  EXPECT_EQ(Slurp(dir / "whole/tiny/eval.csv"), Slurp(dir / "parts/tiny/eval.csv"));
  // Nothing to resume is a usage error.
  EXPECT_EQ(Gaitlab("run tiny.yaml --out nothing --resume", dir).exit_code, 2);
  fs::remove_all(dir);
}

// Issue 23's training keys all at once, on a task easy enough that cycles complete and chains
// form: chained cycles, the validation suite and its finalists, the randomization curriculum, hard
// plants, the late torque term, n-step returns, the learning-rate schedule, the greedy average, a
// command history and ramps per cycle. Stopped at a checkpoint and resumed, the run is the
// uninterrupted one.
TEST(Run, TailsTrainingKeysResumeExactly) {
  const auto dir = TempDir("tails");
  WriteText(dir / "easy.yaml", R"(name: easy
load: {mass_kg: 3}
gait: {points_per_cycle: 4, stride_m: 0.03, step_height_m: 0.01, stance_clearance_m: 0.015}
task: {reach_threshold_m: 0.03, home_spread_deg: 5, max_steps_per_point: 12}
train: {max_attempts: 40, eval_every_attempts: 10, eval_cycles: 1, checkpoint_every_attempts: 20,
  chain_cycles: 3, select_on: suite, validation_chains: 2, validation_chain_cycles: 2,
  randomize_width_start: 0, randomize_widen_window: 2, randomize_widen_completion: 0.5,
  hard_plant_probability: 0.5, torque_start: accurate, torque_ramp_attempts: 3, finalists: 2,
  finalist_chains: 2}
randomize: {payload_scale: [0.7, 1.3], latency_s: [0, 0.02]}
reward: {torque_balance: 0.1}
dqn: {learning_starts: 50, epsilon_decay_steps: 2000, replay_capacity: 5000, n_step: 3,
  average_tau: 0.01, lr_schedule: cosine, lr_decay_steps: 3000}
eval: {cycles: 2, suite: {nominal: {}, heavier: {load.mass_kg: 3.9}}}
state: {include_previous_action: true, previous_actions: 3}
ramp: {enabled: true, per_cycle: true}
output: {figures: false}
)");
  ASSERT_EQ(Gaitlab("run easy.yaml --out whole", dir).exit_code, 0);
  ASSERT_EQ(Gaitlab("run easy.yaml --out parts --set train.max_attempts=20", dir).exit_code, 0);
  const auto resumed = Gaitlab("run easy.yaml --out parts --resume", dir);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(TrainRowsWithoutWall(dir / "whole/easy"), TrainRowsWithoutWall(dir / "parts/easy"));
  EXPECT_EQ(Slurp(dir / "whole/easy/eval.csv"), Slurp(dir / "parts/easy/eval.csv"));
  // The keys did their work: cycles completed (so chains formed) and failed (so hard plants were
  // kept), and the curriculum reached the full ranges.
  const std::string train = Slurp(dir / "whole/easy/train.csv");
  EXPECT_NE(train.find(",1,none,"), std::string::npos) << train;
  EXPECT_NE(train.find(",0,timeout,"), std::string::npos) << train;
  EXPECT_NE(Slurp(dir / "whole/easy/log.txt").find("randomization widened to 1.00"),
            std::string::npos);
  fs::remove_all(dir);
}

// A task the finalists' tests train on in 40 attempts, with a two-condition validation suite.
constexpr const char* kFinalistsExperiment = R"(name: easy
load: {mass_kg: 3}
gait: {points_per_cycle: 4, stride_m: 0.03, step_height_m: 0.01}
task: {reach_threshold_m: 0.03, home_spread_deg: 5, max_steps_per_point: 12}
train: {max_attempts: 40, eval_every_attempts: 4, eval_cycles: 2, validation_chain_cycles: 2,
  finalist_chains: 3}
dqn: {learning_starts: 50, epsilon_decay_steps: 2000, replay_capacity: 5000}
eval: {cycles: 2, suite: {nominal: {}, lighter: {load.mass_kg: 2.1, load.model_mass_kg: 3}}}
output: {figures: false}
)";

// train.finalists: the screening keeps its best policies, each is graded again on the validation
// suite, and the best of that second grade (not the screening's best) is the policy. Training is
// the same with and without them, and without them (the default) nothing of theirs is written.
TEST(Run, FinalistsGradedAgainChooseThePolicy) {
  const auto dir = TempDir("finalists");
  WriteText(dir / "easy.yaml", kFinalistsExperiment);
  ASSERT_EQ(Gaitlab("run easy.yaml --out plain", dir).exit_code, 0);
  const auto r = Gaitlab("run easy.yaml --out final --set train.finalists=3", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path plain = dir / "plain/easy", final = dir / "final/easy";
  EXPECT_EQ(TrainRowsWithoutWall(plain), TrainRowsWithoutWall(final));
  EXPECT_FALSE(fs::exists(plain / "finalists.csv"));
  EXPECT_FALSE(fs::exists(plain / "finalist_0.ckpt"));

  // Ten evaluations and the last policy's compete for three places.
  const Csv f = ReadCsv(final / "finalists.csv");
  ASSERT_EQ(f.rows.size(), 3u);
  auto better = [](double c, double rms, double than_c, double than_rms) {
    return c > than_c || (c == than_c && rms < than_rms);
  };
  std::size_t chosen = f.rows.size();
  for (std::size_t i = 0; i < f.rows.size(); ++i) {
    if (f.Cell(i, "chosen") == "1") {
      ASSERT_EQ(chosen, f.rows.size()) << "two chosen";
      chosen = i;
    }
    // Best screened first.
    if (i > 0) {
      EXPECT_FALSE(better(f.Number(i, "screen_completion"), f.Number(i, "screen_rms_mm"),
                          f.Number(i - 1, "screen_completion"), f.Number(i - 1, "screen_rms_mm")));
    }
  }
  ASSERT_LT(chosen, f.rows.size());
  // The chosen one ran every condition, and none graded beats it.
  EXPECT_EQ(f.Cell(chosen, "grade_conditions"), "2");
  for (std::size_t i = 0; i < f.rows.size(); ++i) {
    EXPECT_FALSE(better(f.Number(i, "grade_completion"), f.Number(i, "grade_rms_mm"),
                        f.Number(chosen, "grade_completion"), f.Number(chosen, "grade_rms_mm")))
        << "row " << i << " beats the chosen row " << chosen;
  }
  // policy.ckpt is that finalist, byte for byte, and the final evaluation ran it.
  EXPECT_EQ(Slurp(final / "policy.ckpt"), Slurp(final / f.Cell(chosen, "file")));
  EXPECT_NE(Slurp(final / "log.txt").find("finalists: 3 graded again on 6 cycles per condition"),
            std::string::npos);
  fs::remove_all(dir);
}

// train.finalist_chain_cycles: the finalists' grade runs a long chain of ramp cycles first (ramps
// drawn per cycle), and a finalist that loses cycles there is not chosen, however well it does in
// the suite's short chains. On this seed the suite alone chooses a finalist that loses some of 30
// chained cycles while another finalist does better in its worst condition, the chain included.
// The key acts after training: a finished run resumed with it is graded again, as a run that had
// it from the start (train.finalists, which decides what training keeps, may not change).
TEST(Run, FinalistsLosingChainedRampCyclesAreNotChosen) {
  const auto dir = TempDir("finalist_chain");
  WriteText(dir / "easy.yaml", kFinalistsExperiment);
  const std::string run =
      "run easy.yaml --seed 4 --set ramp.enabled=true "
      "--set ramp.appear_probability=0.5 --set train.finalists=3";
  const std::string chain = " --set train.finalist_chain_cycles=30";
  ASSERT_EQ(Gaitlab(run + " --out suite", dir).exit_code, 0);
  const auto r = Gaitlab(run + chain + " --out chain", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path suite = dir / "suite/easy", chained = dir / "chain/easy";
  EXPECT_EQ(TrainRowsWithoutWall(suite), TrainRowsWithoutWall(chained));

  auto chosen_row = [](const Csv& f) {
    std::size_t chosen = f.rows.size();
    for (std::size_t i = 0; i < f.rows.size(); ++i) {
      if (f.Cell(i, "chosen") == "1") chosen = i;
    }
    return chosen;
  };
  const Csv plain = ReadCsv(suite / "finalists.csv");
  const Csv f = ReadCsv(chained / "finalists.csv");
  ASSERT_EQ(plain.rows.size(), 3u);
  ASSERT_EQ(f.rows.size(), 3u);
  for (std::size_t i = 0; i < plain.rows.size(); ++i) {
    EXPECT_TRUE(std::isnan(plain.Number(i, "chain_completion"))) << "row " << i;
    // The chain runs first, so every finalist has its verdict, and the grade counts it.
    ASSERT_FALSE(std::isnan(f.Number(i, "chain_completion"))) << "row " << i;
    EXPECT_LE(f.Number(i, "grade_completion"), f.Number(i, "chain_completion")) << "row " << i;
    EXPECT_EQ(f.Cell(i, "file"), plain.Cell(i, "file"));
  }
  const std::size_t by_suite = chosen_row(plain), chosen = chosen_row(f);
  ASSERT_LT(by_suite, plain.rows.size());
  ASSERT_LT(chosen, f.rows.size());
  // The chain and both suite conditions ran for the chosen one, and none graded beats it.
  EXPECT_EQ(f.Cell(chosen, "grade_conditions"), "3");
  for (std::size_t i = 0; i < f.rows.size(); ++i) {
    EXPECT_FALSE(f.Number(i, "grade_completion") > f.Number(chosen, "grade_completion") ||
                 (f.Number(i, "grade_completion") == f.Number(chosen, "grade_completion") &&
                  f.Number(i, "grade_rms_mm") < f.Number(chosen, "grade_rms_mm")))
        << "row " << i << " beats the chosen row " << chosen;
  }
  // The suite's choice loses chained cycles, more than the chosen one loses anywhere: not chosen.
  ASSERT_LT(f.Number(by_suite, "chain_completion"), f.Number(chosen, "grade_completion"))
      << "on this seed the suite's choice no longer loses chained cycles: the test needs a seed "
         "where it does";
  EXPECT_NE(chosen, by_suite);
  EXPECT_EQ(Slurp(chained / "policy.ckpt"), Slurp(chained / f.Cell(chosen, "file")));
  EXPECT_NE(Slurp(chained / "log.txt").find("and 30 chained"), std::string::npos);

  // Resumed after training with the chain, the suite-only run is graded as the chained run was.
  fs::copy(dir / "suite", dir / "resumed", fs::copy_options::recursive);
  const auto resumed = Gaitlab(run + chain + " --out resumed --resume", dir);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(Slurp(dir / "resumed/easy/finalists.csv"), Slurp(chained / "finalists.csv"));
  EXPECT_EQ(Slurp(dir / "resumed/easy/policy.ckpt"), Slurp(chained / "policy.ckpt"));
  const auto refused =
      Gaitlab(run + chain + " --out resumed --resume --set train.finalists=2", dir);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("train.finalists 3 then, 2 now"), std::string::npos) << refused.err;
  fs::remove_all(dir);
}

TEST(Run, SweepRunsTheGridAndPrintRunsReproducesIt) {
  const auto dir = TempDir("sweep");
  WriteText(dir / "grid.yaml", R"(name: tiny
load: {mass_kg: 3}
train: {max_attempts: 4, eval_every_attempts: 0, eval_cycles: 1}
dqn: {learning_starts: 200, replay_capacity: 5000}
eval: {cycles: 1}
output: {figures: false}
sweep:
  load.mass_kg: [3, 7]
  seed: [1, 2]
compare:
  metrics: [torque_diff_nm, completion_rate]
  by: [load.mass_kg]
  against: seed
)");
  const auto r = Gaitlab("run grid.yaml --out runs --jobs 2", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path sweep = dir / "runs/tiny";
  for (const char* v : {"load.mass_kg=3,seed=1", "load.mass_kg=3,seed=2", "load.mass_kg=7,seed=1",
                        "load.mass_kg=7,seed=2"}) {
    EXPECT_TRUE(fs::exists(sweep / v / "summary.json")) << v;
  }
  for (const char* f : {"table.csv", "table.md", "table.png"})
    EXPECT_TRUE(fs::exists(sweep / f)) << f;
  // table.csv: 2 groups × 2 seeds × 2 metrics rows, one run each.
  const std::string table = Slurp(sweep / "table.csv");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 1 + 2 * 2 * 2);
  EXPECT_NE(table.find("load.mass_kg=3,1,torque_diff_nm"), std::string::npos) << table;
  EXPECT_NE(table.find("load.mass_kg=7,2,completion_rate"), std::string::npos) << table;
  // sweep.json: the command, the revision and the wall time a quoted figure needs beside it.
  const auto record = nlohmann::json::parse(Slurp(sweep / "sweep.json"));
  EXPECT_EQ(record["runs"], 4);
  EXPECT_TRUE(record["failed"].empty());
  EXPECT_FALSE(record["revision"].get<std::string>().empty());
  EXPECT_NE(record["command"].get<std::string>().find("grid.yaml"), std::string::npos);
  EXPECT_GT(record["wall_s"].get<double>(), 0.0);
  EXPECT_EQ(record["jobs"], 2);

  // --print-runs: one command per variant; run one by one they give the same folders.
  const auto printed = Gaitlab("run grid.yaml --out again --print-runs", dir);
  ASSERT_EQ(printed.exit_code, 0);
  std::istringstream lines(printed.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    ASSERT_EQ(line.rfind("gaitlab run ", 0), 0u) << line;
    ASSERT_EQ(Gaitlab(line.substr(std::string("gaitlab ").size()), dir).exit_code, 0) << line;
    ++n;
  }
  EXPECT_EQ(n, 4);
  for (const char* v : {"load.mass_kg=3,seed=1", "load.mass_kg=7,seed=2"}) {
    EXPECT_EQ(Deterministic(Summary(sweep / v)), Deterministic(Summary(dir / "again/tiny" / v)))
        << v;
  }
  // gaitlab compare over the sweep folder gives the same table.
  ASSERT_EQ(Gaitlab("compare runs/tiny --out cmp --metric torque_diff_nm --metric completion_rate "
                    "--by load.mass_kg --against seed --no-figures",
                    dir)
                .exit_code,
            0);
  EXPECT_EQ(Slurp(dir / "cmp/table.csv"), table);
  // A sweep member can be evaluated again from its own config.yaml (named tiny/<variant>), and
  // gives its evaluation to the digit (issue 24).
  const fs::path member = sweep / "load.mass_kg=7,seed=2";
  const nlohmann::json summary = Deterministic(Summary(member));
  const auto again = Gaitlab("eval " + member.string(), dir);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(Deterministic(Summary(member)), summary);
  fs::remove_all(dir);
}

// A run folder written before the figures were sized in mm and pt (the reference run with its
// config.yaml as it was then, render.*_px keys and all) is still evaluated and compared: the old
// keys are named in a warning and ignored.
TEST(Run, AnOldRunFolderWithPixelSizeKeysIsStillEvaluatedAndCompared) {
  const auto dir = TempDir("old_run");
  fs::copy(fs::path(GAITLAB_SOURCE_DIR) / "assets/reference_run", dir / "old",
           fs::copy_options::recursive);
  fs::copy_file(
      fs::path(GAITLAB_SOURCE_DIR) / "tests/app_unit/fixtures/config_before_pt_sizes.yaml",
      dir / "old/config.yaml", fs::copy_options::overwrite_existing);
  const auto eval = Gaitlab("eval old --cycles 1 --set output.figures=false", dir);
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_NE(eval.err.find("render.panel_width_px is retired and ignored: use render.width_mm"),
            std::string::npos)
      << eval.err;
  EXPECT_EQ(Summary(dir / "old")["eval_cycles"], 1);
  const auto compare = Gaitlab("compare old --out cmp --no-figures", dir);
  ASSERT_EQ(compare.exit_code, 0) << compare.err;
  EXPECT_TRUE(fs::exists(dir / "cmp/table.md"));
  fs::remove_all(dir);
}

}  // namespace
