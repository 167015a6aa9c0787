// gaitlab tune's search spaces (app/lab/tune_space.h): the project's spaces load against the
// experiments they tune, every setting is documented, and mistakes are named by file, line and key.

#include "app/lab/tune_space.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace app::lab {
namespace {

namespace fs = std::filesystem;

const fs::path kTune = fs::path(GAITLAB_SOURCE_DIR) / "experiments/tune";

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A temporary file of the running test's own: ctest runs each test as its own process, side by
// side, so a name shared by two tests is a race.
fs::path TestFile(const std::string& name) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  return fs::path(::testing::TempDir()) / (std::string(test->name()) + "_" + name);
}

// A space written to a temporary file, loaded against experiments/tune/tiny.yaml; the error.
std::string ErrorOf(const std::string& text) {
  const fs::path file = TestFile("space.yaml");
  std::ofstream(file) << text;
  try {
    LoadTuneSpace(file.string(), LoadExperiment((kTune / "tiny.yaml").string(), {}).config);
  } catch (const schema::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TuneSpaceTest, TheProjectsSpacesLoadAgainstTheirExperiments) {
  const std::map<std::string, std::string> experiment_of{{"smoke.yaml", "tiny.yaml"},
                                                         {"torque.yaml", "torque_7kg.yaml"}};
  int spaces = 0;
  for (const auto& entry : fs::directory_iterator(kTune)) {
    if (ReadText(entry.path()).find("\nparams:") == std::string::npos) continue;
    ++spaces;
    const auto it = experiment_of.find(entry.path().filename().string());
    ASSERT_NE(it, experiment_of.end()) << entry.path() << ": a space this test does not know";
    const ExperimentConfig base = LoadExperiment((kTune / it->second).string(), {}).config;
    const TuneSpace space = LoadTuneSpace(entry.path().string(), base);
    EXPECT_FALSE(space.params.empty()) << entry.path();
  }
  EXPECT_EQ(spaces, 2);
}

TEST(TuneSpaceTest, EverySettingIsInTheDocs) {
  const std::string docs = ReadText(fs::path(GAITLAB_SOURCE_DIR) / "docs/tuning.md");
  for (const schema::KeyInfo& k : TuneSettingsSchema().Keys()) {
    EXPECT_NE(docs.find("| `" + k.key + "` | " + k.default_value.substr(0, 3)), std::string::npos)
        << k.key << " (default " << k.default_value << ") is not in docs/tuning.md's settings";
  }
}

TEST(TuneSpaceTest, DefaultsAreIssue23sTuningAndReportSeeds) {
  const TuneSettings s;
  EXPECT_EQ(s.seeds, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(s.report_seeds.front(), 101);
  EXPECT_EQ(s.report_seeds.back(), 110);
}

TEST(TuneSpaceTest, MistakesAreNamedByLineAndKeyAllTogether) {
  const std::string e = ErrorOf(
      "seeds: [1, 2]\n"
      "samplr: tpe\n"
      "params:\n"
      "  dqn.lrr: {log_uniform: [1.0e-4, 1.0e-2]}\n"
      "  reward.path: {uniform: [0.5, 0.1]}\n"
      "  dqn.lr: {log_uniform: [0, 1.0e-2]}\n"
      "  train.eval_cycles: {int: [1, 2000]}\n"
      "  train.torque_start: {categorical: [always, sometimes]}\n");
  EXPECT_NE(e.find(":2: key 'samplr': unknown setting, did you mean 'sampler'?"), std::string::npos)
      << e;
  EXPECT_NE(e.find(":4: key 'dqn.lrr': unknown experiment key, did you mean 'dqn.lr'?"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find(":5: key 'reward.path': uniform: LOW must be below HIGH"), std::string::npos)
      << e;
  EXPECT_NE(e.find(":6: key 'dqn.lr': log_uniform: LOW must be above 0"), std::string::npos) << e;
  EXPECT_NE(e.find(":7: key 'train.eval_cycles': HIGH 2000 is outside what the key allows"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find(":8: key 'train.torque_start': choice sometimes is outside what the key allows"),
            std::string::npos)
      << e;
}

TEST(TuneSpaceTest, ASpaceWithoutParamsOrWithAnIntOnANumberIsRefused) {
  EXPECT_NE(ErrorOf("seeds: [1]\n").find("key 'params': missing"), std::string::npos);
  EXPECT_NE(ErrorOf("params:\n  dqn.lr: {int: [1, 2]}\n")
                .find("key 'dqn.lr': int draws integers, and this key is number"),
            std::string::npos);
}

TEST(TuneSpaceTest, TheStudysRecordLeavesOutWhatChangesNoTrial) {
  const fs::path a = TestFile("a.yaml");
  const fs::path b = TestFile("b.yaml");
  std::ofstream(a) << "description: one\nparams:\n  reward.path: {uniform: [0, 1]}\n";
  std::ofstream(b) << "description: two\nreport_seeds: [201]\nheartbeat_s: 2\n"
                      "params:\n  reward.path: {uniform: [0, 1]}\n";
  const ExperimentConfig base = LoadExperiment((kTune / "tiny.yaml").string(), {}).config;
  EXPECT_EQ(TuneSpaceJson(LoadTuneSpace(a.string(), base)),
            TuneSpaceJson(LoadTuneSpace(b.string(), base)));
  std::ofstream(b) << "params:\n  reward.path: {uniform: [0, 0.9]}\n";
  EXPECT_NE(TuneSpaceJson(LoadTuneSpace(a.string(), base)),
            TuneSpaceJson(LoadTuneSpace(b.string(), base)));
}

TEST(TuneSpaceTest, TheTorqueObjectiveNeedsTheTermAndIsRecordedOnlyWhenChosen) {
  // tiny.yaml's reward.torque_balance is 0: the objective has nothing to compare with the seed
  // without the term unless the space chooses the weight.
  const std::string off =
      ErrorOf("objective: torque_balance\nparams:\n  reward.path: {uniform: [0, 1]}\n");
  EXPECT_NE(off.find(":1: key 'objective': torque_balance compares each seed with the same seed "
                     "without the term, and the experiment's reward.torque_balance is 0"),
            std::string::npos)
      << off;
  EXPECT_NE(ErrorOf("objective: torque\nparams:\n  reward.path: {uniform: [0, 1]}\n")
                .find("key 'objective'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("min_completion: 1.5\nparams:\n  reward.path: {uniform: [0, 1]}\n")
                .find("key 'min_completion'"),
            std::string::npos);
  const fs::path tracking = TestFile("tracking.yaml");
  const fs::path torque = TestFile("torque.yaml");
  std::ofstream(tracking)
      << "min_completion: 0.5\nparams:\n  reward.torque_balance: {uniform: [0, 1]}\n";
  std::ofstream(torque) << "objective: torque_balance\nmin_completion: 0.9\n"
                           "params:\n  reward.torque_balance: {uniform: [0, 1]}\n";
  const ExperimentConfig base = LoadExperiment((kTune / "tiny.yaml").string(), {}).config;
  // A tracking space's record is what it was before the key (a study made then resumes).
  const nlohmann::json t = TuneSpaceJson(LoadTuneSpace(tracking.string(), base));
  EXPECT_FALSE(t.contains("objective"));
  EXPECT_FALSE(t.contains("min_completion"));
  const nlohmann::json q = TuneSpaceJson(LoadTuneSpace(torque.string(), base));
  EXPECT_EQ(q["objective"], "torque_balance");
  EXPECT_EQ(q["min_completion"], 0.9);
}

TEST(TuneSpaceTest, TheProjectsTorqueSpaceScoresTheTorqueTerm) {
  const ExperimentConfig base = LoadExperiment((kTune / "torque_7kg.yaml").string(), {}).config;
  const TuneSpace space = LoadTuneSpace((kTune / "torque.yaml").string(), base);
  EXPECT_EQ(space.settings.objective, "torque_balance");
  EXPECT_EQ(space.settings.min_completion, 1.0);
}

}  // namespace
}  // namespace app::lab
