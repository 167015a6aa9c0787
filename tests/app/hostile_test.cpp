// Hostile inputs through the real binary: each gets a clear message and the right exit code in
// bounded time, and a refused run writes nothing.

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/app/gaitlab_process.h"

namespace {

namespace fs = std::filesystem;
using gaitlab_test::Gaitlab;
using gaitlab_test::Slurp;
using gaitlab_test::TempDir;
using gaitlab_test::WriteText;

const fs::path kReference = fs::path(GAITLAB_SOURCE_DIR) / "assets/reference_run";

// Runs `gaitlab ARGS` in `dir` and checks: exit code `code`, `message` in stderr, no run folder.
void ExpectRefused(const fs::path& dir, const std::string& args, int code,
                   const std::string& message) {
  const auto r = Gaitlab(args + " --out runs", dir);
  EXPECT_EQ(r.exit_code, code) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
  EXPECT_LT(r.err.size(), 16384u) << "the error must stay short";
  EXPECT_FALSE(fs::exists(dir / "runs")) << args << " wrote a run folder";
}

// n levels of anchors, each a list of 10 aliases of the one before: 10^n elements.
std::string AliasBomb(int levels) {
  std::string yaml = "x0: &a0 [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]\n";
  for (int i = 1; i <= levels; ++i) {
    yaml += "x" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) yaml += (k ? ", *a" : "*a") + std::to_string(i - 1);
    yaml += "]\n";
  }
  return yaml;
}

TEST(Hostile, AliasBombsAreRefusedWithoutExpandingThem) {
  const auto dir = TempDir("alias");
  // 10^8 elements under a list key: refused by the node limit, not printed.
  WriteText(dir / "list.yaml", AliasBomb(7) + "actions:\n  levels_rad_s: *a7\n");
  const auto start = std::chrono::steady_clock::now();
  ExpectRefused(dir, "run list.yaml", 2, "YAML nodes");
  // A map bomb under sweep:.
  std::string sweep = "l0: &l0 {a: 1, b: 1, c: 1, d: 1, e: 1, f: 1, g: 1, h: 1, i: 1, j: 1}\n";
  for (int i = 1; i <= 5; ++i) {
    sweep += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " {";
    for (char k = 'a'; k <= 'j'; ++k) {
      sweep += std::string(k == 'a' ? "" : ", ") + k + ": *l" + std::to_string(i - 1);
    }
    sweep += "}\n";
  }
  WriteText(dir / "sweep.yaml", sweep + "sweep: *l5\n");
  ExpectRefused(dir, "run sweep.yaml", 2, "YAML nodes");
  // A --set value of 10^6 elements.
  std::string value = "[&v0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]";
  for (int i = 1; i <= 5; ++i) {
    value += ", &v" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) value += (k ? ", *v" : "*v") + std::to_string(i - 1);
    value += "]";
  }
  WriteText(dir / "plain.yaml", "seed: 1\n");
  ExpectRefused(dir, "run plain.yaml --set 'actions.levels_rad_s=" + value + "]'", 2,
                "VALUE has more than 100000 YAML nodes");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
  fs::remove_all(dir);
}

TEST(Hostile, ExtendsFanOutAndHugeFilesAreBounded) {
  const auto dir = TempDir("fanout");
  // Each level extends the next twice: 2^25 reads without a limit.
  for (int i = 0; i < 25; ++i) {
    const std::string next = "f" + std::to_string(i + 1) + ".yaml";
    WriteText(dir / ("f" + std::to_string(i) + ".yaml"),
              i < 24 ? "extends: [" + next + ", " + next + "]\n" : "seed: 1\n");
  }
  ExpectRefused(dir, "run f0.yaml", 2, "too many files");
  // A file of unknown keys: the report is capped.
  std::string unknown;
  for (int i = 0; i < 20000; ++i) unknown += "unknown_" + std::to_string(i) + ": 1\n";
  WriteText(dir / "unknown.yaml", unknown);
  const auto r = Gaitlab("run unknown.yaml --out runs", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("19950 more mistakes"), std::string::npos) << r.err.substr(0, 300);
  // Over the size limit: refused unread.
  WriteText(dir / "big.yaml", std::string(2 << 20, '#'));
  ExpectRefused(dir, "run big.yaml", 2, "more than the limit of 1048576");
  fs::remove_all(dir);
}

TEST(Hostile, FilesThatAreNotFilesAreNamed) {
  const auto dir = TempDir("notfiles");
  ASSERT_EQ(::mkfifo((dir / "fifo.yaml").c_str(), 0600), 0);
  ExpectRefused(dir, "run fifo.yaml", 2, "fifo.yaml: cannot read the file: not a regular file");
  fs::create_directories(dir / "folder.yaml");
  ExpectRefused(dir, "run folder.yaml", 2, "folder.yaml: cannot read the file: it is a directory");
  WriteText(dir / "zero.yaml", "gait:\n  type: points\n  points_file: /dev/zero\n");
  ExpectRefused(dir, "run zero.yaml", 2, "gait.points_file");
  // Checkpoints: a device and a folder in place of policy.ckpt.
  fs::copy(kReference, dir / "ref", fs::copy_options::recursive);
  fs::remove(dir / "ref/policy.ckpt");
  fs::create_symlink("/dev/urandom", dir / "ref/policy.ckpt");
  auto r = Gaitlab("eval ref --no-figures", dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("ref/policy.ckpt: not a regular file"), std::string::npos) << r.err;
  fs::remove(dir / "ref/policy.ckpt");
  fs::create_directories(dir / "ref/policy.ckpt");
  r = Gaitlab("eval ref --no-figures", dir);
  EXPECT_NE(r.err.find("ref/policy.ckpt: it is a directory"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "ref/log.txt")) << "a refused eval must not log";
  fs::remove_all(dir);
}

TEST(Hostile, NumbersAndPoliciesThatDoNotFitAreRefused) {
  const auto dir = TempDir("numbers");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  ExpectRefused(dir, "run tiny.yaml --seed -1", 2, "key 'seed': expected an unsigned integer");
  ExpectRefused(dir, "run tiny.yaml --seed 99999999999999999999999", 2,
                "key 'seed': expected an unsigned integer");
  ExpectRefused(dir, "run tiny.yaml --set dqn.replay_capacity=1e8", 2,
                "key 'dqn.replay_capacity': expected at most");
  ExpectRefused(dir, "run tiny.yaml --set policy_from=/nonexistent", 2,
                "/nonexistent/policy.ckpt does not exist");
  // The reference policy (the quick start's) takes 8 state values (velocities included) and 27
  // actions.
  const std::string reference = "'" + kReference.string() + "'";
  ExpectRefused(dir,
                "run tiny.yaml --set state.include_velocities=false --set policy_from=" + reference,
                2, "the policy's network takes 8 state");
  ExpectRefused(dir,
                "run tiny.yaml --set state.include_velocities=true --set policy_from=" + reference +
                    " --set 'actions.levels_rad_s=[-0.5, -0.2, 0, 0.2, 0.5]'",
                2, "chooses among 27 actions");
  fs::copy(kReference, dir / "ref", fs::copy_options::recursive);
  const auto r = Gaitlab("eval ref --set state.include_velocities=false --no-figures", dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("state.*"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

TEST(Hostile, ResumeWithACorruptPolicyFailsBeforeTraining) {
  const auto dir = TempDir("corrupt_resume");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  ASSERT_EQ(Gaitlab("run tiny.yaml --out runs --set train.max_attempts=6", dir).exit_code, 0);
  const std::string before = Slurp(dir / "runs/tiny/train.csv");
  WriteText(dir / "runs/tiny/policy.ckpt", "GLDQNCKP garbage");
  const auto r = Gaitlab("run tiny.yaml --out runs --resume", dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("policy.ckpt"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(dir / "runs/tiny/train.csv"), before) << "nothing may have trained";
  fs::remove_all(dir);
}

TEST(Hostile, SigintEndsTheAttemptWritesLastCkptAndResumesExactly) {
  const auto dir = TempDir("sigint");
  WriteText(dir / "tiny.yaml", gaitlab_test::kTinyExperiment);
  const std::string set = " --set train.max_attempts=80 --set train.checkpoint_every_attempts=5";
  ASSERT_EQ(Gaitlab("run tiny.yaml --out whole" + set, dir).exit_code, 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ASSERT_EQ(chdir(dir.c_str()), 0);
    freopen("stop.err", "w", stderr);
    freopen("/dev/null", "w", stdout);
    execl(GAITLAB_BIN, "gaitlab", "run", "tiny.yaml", "--out", "parts", "--set",
          "train.max_attempts=80", "--set", "train.checkpoint_every_attempts=5", nullptr);
    _exit(127);
  }
  // Interrupt once training has written its first checkpoint.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(dir / "parts/tiny/train.csv") && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "SIGINT must not kill the process";
  const std::string err = Slurp(dir / "stop.err");
  if (WEXITSTATUS(status) == 0) GTEST_SKIP() << "training ended before the signal arrived";
  EXPECT_EQ(WEXITSTATUS(status), 1) << err;
  EXPECT_NE(err.find("last.ckpt is written; continue with: gaitlab run tiny.yaml --out parts"),
            std::string::npos)
      << err;
  EXPECT_TRUE(fs::exists(dir / "parts/tiny/last.ckpt"));
  EXPECT_FALSE(fs::exists(dir / "parts/tiny/summary.json"));
  const auto resumed = Gaitlab("run tiny.yaml --out parts" + set + " --resume", dir);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(gaitlab_test::TrainRowsWithoutWall(dir / "whole/tiny"),
            gaitlab_test::TrainRowsWithoutWall(dir / "parts/tiny"));
  EXPECT_EQ(Slurp(dir / "whole/tiny/eval.csv"), Slurp(dir / "parts/tiny/eval.csv"));
  fs::remove_all(dir);
}

}  // namespace
