// The run's one table of seed streams (RunSeed): no two generators of a run share a seed, whatever
// the offset or the number of attempts, and the offset moves the evaluation streams only.

#include <cstdint>
#include <unordered_set>
#include <vector>

#include <gtest/gtest.h>

#include "app/lab/experiment.h"

namespace app::lab {
namespace {

// Every seed a run of `config` draws from, over `indices` attempts, intervals and conditions.
std::vector<std::uint64_t> AllSeeds(const ExperimentConfig& config, std::uint64_t indices) {
  std::vector<std::uint64_t> seeds;
  for (const SeedStream single : {SeedStream::kLearner, SeedStream::kEmulator,
                                  SeedStream::kValidation, SeedStream::kEvaluation}) {
    seeds.push_back(RunSeed(config, single));
  }
  for (const SeedStream indexed :
       {SeedStream::kTrainingEnv, SeedStream::kRandomize, SeedStream::kGait, SeedStream::kHardPlant,
        SeedStream::kValidationSuite, SeedStream::kSuite, SeedStream::kFinalist}) {
    for (std::uint64_t i = 0; i < indices; ++i) seeds.push_back(RunSeed(config, indexed, i));
  }
  seeds.push_back(RunSeed(config, SeedStream::kTrainingEnv, kMaxSeedIndex));
  return seeds;
}

TEST(SeedStreamsTest, NoTwoGeneratorsOfARunShareASeed) {
  for (const std::uint64_t seed : {1, 2, 3, 101}) {
    for (const std::uint64_t offset : {std::uint64_t{0}, std::uint64_t{1000}, kMaxSeedOffset}) {
      ExperimentConfig config;
      config.seed = seed;
      config.eval.seed_offset = offset;
      // 20,000 attempts in checkpoint intervals of one attempt, and as many suite conditions.
      const std::vector<std::uint64_t> seeds = AllSeeds(config, 20000);
      const std::unordered_set<std::uint64_t> distinct(seeds.begin(), seeds.end());
      EXPECT_EQ(distinct.size(), seeds.size()) << "seed " << seed << " offset " << offset;
    }
  }
}

// The case that was open: with the offset 0 the training env of the 10,000th attempt (interval
// 100) drew the nominal suite condition's episodes.
TEST(SeedStreamsTest, TrainingNeverMeetsTheSuite) {
  ExperimentConfig config;
  config.eval.seed_offset = 0;
  for (std::uint64_t interval = 0; interval < 100000; ++interval) {
    const std::uint64_t env = RunSeed(config, SeedStream::kTrainingEnv, interval);
    ASSERT_NE(env, RunSeed(config, SeedStream::kSuite, 0)) << interval;
    ASSERT_NE(env, RunSeed(config, SeedStream::kEvaluation)) << interval;
    ASSERT_NE(env, RunSeed(config, SeedStream::kValidationSuite, 0)) << interval;
    ASSERT_NE(env, RunSeed(config, SeedStream::kFinalist, 0)) << interval;
  }
}

TEST(SeedStreamsTest, TheOffsetMovesTheEvaluationStreamsOnly) {
  ExperimentConfig a, b;
  b.eval.seed_offset = a.eval.seed_offset + 1;
  for (const SeedStream training :
       {SeedStream::kLearner, SeedStream::kTrainingEnv, SeedStream::kRandomize, SeedStream::kGait,
        SeedStream::kHardPlant, SeedStream::kEmulator}) {
    EXPECT_EQ(RunSeed(a, training, 3), RunSeed(b, training, 3));
  }
  for (const SeedStream evaluation :
       {SeedStream::kValidation, SeedStream::kValidationSuite, SeedStream::kEvaluation,
        SeedStream::kSuite, SeedStream::kFinalist}) {
    EXPECT_NE(RunSeed(a, evaluation, 3), RunSeed(b, evaluation, 3));
  }
  // And another run seed gives other seeds throughout.
  ExperimentConfig c;
  c.seed = a.seed + 1;
  EXPECT_NE(RunSeed(a, SeedStream::kLearner), RunSeed(c, SeedStream::kLearner));
  EXPECT_NE(RunSeed(a, SeedStream::kSuite, 0), RunSeed(c, SeedStream::kSuite, 0));
}

}  // namespace
}  // namespace app::lab
