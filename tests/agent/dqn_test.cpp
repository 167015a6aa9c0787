// Dqn's bookkeeping: config validation, the learning cadence, target syncs, determinism and
// checkpoints.

#include "agent/dqn.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

namespace agent {
namespace {

constexpr int kStateDim = 5;
constexpr int kActions = 4;

DqnConfig SmallConfig() {
  DqnConfig c;
  c.hidden = {16, 8};
  c.replay_capacity = 500;
  c.batch_size = 16;
  c.learning_starts = 50;
  c.epsilon_decay_steps = 400;
  return c;
}

// Feeds `steps` random transitions (from its own seeded generator) through Act/Remember/Learn.
void Drive(Dqn& dqn, int steps, std::uint64_t env_seed) {
  std::mt19937_64 rng(env_seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> s(dqn.state_dim()), s_next(dqn.state_dim());
  for (float& x : s) x = normal(rng);
  for (int i = 0; i < steps; ++i) {
    const int a = dqn.Act(s);
    for (float& x : s_next) x = normal(rng);
    const float r = normal(rng);
    const bool done = std::uniform_int_distribution<int>(0, 9)(rng) == 0;
    dqn.Remember(s, a, r, s_next, done, false);
    dqn.Learn();
    s = s_next;
  }
}

std::vector<float> Params(const Dqn::Network& net) {
  return {net.parameters().begin(), net.parameters().end()};
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("agent_dqn_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::vector<std::uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

std::string LoadError(const std::string& path) {
  try {
    Dqn::Load(path);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

TEST(DqnConfigTest, DefaultsAreValidAndTheProbesSettings) {
  const DqnConfig c;
  EXPECT_NO_THROW(base::Check(c));
  EXPECT_EQ(c.hidden, (std::vector<int>{64, 64}));
  EXPECT_TRUE(c.double_dqn);
  EXPECT_EQ(c.target_update, "polyak");
  EXPECT_DOUBLE_EQ(c.tau, 0.005);
  EXPECT_DOUBLE_EQ(c.gamma, 0.97);
  EXPECT_EQ(c.replay_capacity, 100000);
  EXPECT_EQ(c.batch_size, 64);
  EXPECT_EQ(c.learning_starts, 2000);
  EXPECT_EQ(c.epsilon_decay_steps, 100000);
  // The settling keys' defaults behave as version 1's learner did.
  EXPECT_EQ(c.n_step, 1);
  EXPECT_EQ(c.lr_schedule, "constant");
  EXPECT_EQ(c.average_tau, 0.0);
}

TEST(DqnConfigTest, CheckNamesTheFieldAndRange) {
  auto message = [](auto mutate) {
    DqnConfig c;
    mutate(c);
    try {
      base::Check(c, "dqn");
    } catch (const base::InvalidField& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message([](DqnConfig& c) { c.lr = 0; }).find("dqn.lr"), std::string::npos);
  EXPECT_NE(message([](DqnConfig& c) { c.gamma = 1.5; }).find("dqn.gamma = 1.5"),
            std::string::npos);
  EXPECT_NE(message([](DqnConfig& c) {
              c.hidden = {64, 0};
            }).find("dqn.hidden[1]"),
            std::string::npos);
  EXPECT_NE(message([](DqnConfig& c) { c.target_update = "soft"; }).find("polyak | hard"),
            std::string::npos);
  EXPECT_NE(message([](DqnConfig& c) { c.batch_size = 200000; }).find("[1, 65536]"),
            std::string::npos);
  EXPECT_NE(message([](DqnConfig& c) {
              c.epsilon_decay = "exponential";
              c.epsilon_end = 0;
            }).find("dqn.epsilon_end"),
            std::string::npos);
  EXPECT_NE(message([](DqnConfig& c) { c.replay_capacity = 10; }).find("dqn.replay_capacity"),
            std::string::npos);
  DqnConfig bad;
  bad.tau = 0;
  EXPECT_THROW(Dqn(kStateDim, kActions, bad, 1), std::invalid_argument);
  EXPECT_THROW(Dqn(0, kActions, DqnConfig{}, 1), std::invalid_argument);
}

TEST(DqnTest, LearningCadenceFollowsStartsTrainEveryAndGradientSteps) {
  DqnConfig c = SmallConfig();
  c.learning_starts = 40;
  c.train_every = 4;
  c.gradient_steps = 3;
  Dqn dqn(kStateDim, kActions, c, 3);
  std::vector<float> s(kStateDim, 0.5f);
  int ran = 0;
  for (int step = 1; step <= 100; ++step) {
    dqn.Remember(s, step % kActions, 1.0f, s, false, false);
    const float loss = dqn.Learn();
    const bool due = step >= 40 && step % 4 == 0;
    EXPECT_EQ(!std::isnan(loss), due) << "step " << step;
    EXPECT_TRUE(std::isnan(dqn.Learn())) << "a second Learn after one Remember runs nothing";
    ran += due ? 1 : 0;
  }
  EXPECT_EQ(dqn.env_steps(), 100);
  EXPECT_EQ(dqn.updates(), 3 * ran);
}

TEST(DqnTest, HardSyncCopiesTheOnlineNetworkEveryNUpdates) {
  DqnConfig c = SmallConfig();
  c.target_update = "hard";
  c.target_sync_every = 5;
  c.learning_starts = c.batch_size;
  Dqn dqn(kStateDim, kActions, c, 5);
  const std::vector<float> initial_target = Params(dqn.target());
  Drive(dqn, c.batch_size + 3, 9);  // 4 updates: no sync yet
  ASSERT_EQ(dqn.updates(), 4);
  EXPECT_EQ(Params(dqn.target()), initial_target);
  EXPECT_NE(Params(dqn.online()), initial_target);
  Drive(dqn, 1, 10);  // the 5th update syncs
  EXPECT_EQ(Params(dqn.target()), Params(dqn.online()));
}

TEST(DqnTest, PolyakMovesTheTargetByTau) {
  DqnConfig c = SmallConfig();
  c.tau = 0.25;
  c.learning_starts = c.batch_size;
  Dqn dqn(kStateDim, kActions, c, 5);
  const std::vector<float> before = Params(dqn.target());
  Drive(dqn, c.batch_size, 9);  // exactly one update
  ASSERT_EQ(dqn.updates(), 1);
  const std::vector<float> online = Params(dqn.online());
  const std::vector<float> after = Params(dqn.target());
  for (std::size_t i = 0; i < after.size(); ++i) {
    ASSERT_NEAR(after[i], 0.75f * before[i] + 0.25f * online[i], 1e-6f) << i;
  }
}

TEST(DqnTest, SameSeedSameParametersAfterThousandUpdates) {
  DqnConfig c = SmallConfig();
  Dqn a(kStateDim, kActions, c, 42);
  Dqn b(kStateDim, kActions, c, 42);
  Dqn other(kStateDim, kActions, c, 43);
  const int steps = static_cast<int>(c.learning_starts) + 999;
  Drive(a, steps, 1);
  Drive(b, steps, 1);
  Drive(other, steps, 1);
  ASSERT_EQ(a.updates(), 1000);
  EXPECT_EQ(Params(a.online()), Params(b.online()));
  EXPECT_EQ(Params(a.target()), Params(b.target()));
  EXPECT_NE(Params(a.online()), Params(other.online()));
}

TEST(DqnTest, EpsilonFollowsTheScheduleOverEnvironmentSteps) {
  DqnConfig c = SmallConfig();
  c.epsilon_start = 1.0;
  c.epsilon_end = 0.1;
  c.epsilon_decay_steps = 100;
  Dqn dqn(kStateDim, kActions, c, 1);
  EXPECT_DOUBLE_EQ(dqn.epsilon(), 1.0);
  Drive(dqn, 50, 2);
  EXPECT_NEAR(dqn.epsilon(), 0.55, 1e-12);
  Drive(dqn, 100, 3);
  EXPECT_DOUBLE_EQ(dqn.epsilon(), 0.1);
}

TEST(DqnTest, GreedyWhenEpsilonIsZero) {
  DqnConfig c = SmallConfig();
  c.epsilon_start = 0;
  c.epsilon_end = 0;
  Dqn dqn(kStateDim, kActions, c, 1);
  std::mt19937_64 rng(4);
  std::normal_distribution<float> normal;
  for (int i = 0; i < 50; ++i) {
    std::vector<float> s(kStateDim);
    for (float& x : s) x = normal(rng);
    const std::vector<float> q = dqn.QValues(s);
    const int best = static_cast<int>(std::max_element(q.begin(), q.end()) - q.begin());
    EXPECT_EQ(dqn.ActGreedy(s), best);
    EXPECT_EQ(dqn.Act(s), best);
  }
}

TEST(DqnTest, NStepTransitionsReachTheReplayAsComputed) {
  DqnConfig c = SmallConfig();
  c.n_step = 2;
  c.gamma = 0.9;
  Dqn dqn(1, kActions, c, 3);
  auto step = [&](float s, float r, bool terminal, bool truncated) {
    const float s_next = s + 1;
    dqn.Remember({&s, 1}, 1, r, {&s_next, 1}, terminal, truncated);
  };
  // An episode of three steps cut by a time limit: returns r0 + γr1, r1 + γr2, r2, each
  // bootstrapping (done 0) from the state two steps on, or from the last state for the last.
  step(0, 1, false, false);
  EXPECT_EQ(dqn.replay().size(), 0) << "a 2-step return waits for the second reward";
  step(1, 2, false, false);
  step(2, 4, false, true);
  ASSERT_EQ(dqn.replay().size(), 3);
  const std::vector<float> returns{1 + 0.9f * 2, 2 + 0.9f * 4, 4};
  const std::vector<float> next{2, 3, 3};
  const std::vector<float> discounts{0.81f, 0.81f, 0.9f};
  for (int i = 0; i < 3; ++i) {
    EXPECT_FLOAT_EQ(dqn.replay().reward(i), returns[i]) << i;
    EXPECT_EQ(dqn.replay().next_state(i)[0], next[i]) << i;
    EXPECT_FLOAT_EQ(dqn.replay().discount(i), discounts[i]) << i;
    EXPECT_FALSE(dqn.replay().done(i)) << "a truncation bootstraps";
  }
  // The next episode ends in a terminal state after two steps: no bootstrap, and nothing of the
  // first episode in its returns.
  step(10, 8, false, false);
  step(11, 16, true, false);
  ASSERT_EQ(dqn.replay().size(), 5);
  EXPECT_FLOAT_EQ(dqn.replay().reward(3), 8 + 0.9f * 16);
  EXPECT_FLOAT_EQ(dqn.replay().reward(4), 16);
  EXPECT_TRUE(dqn.replay().done(3));
  EXPECT_TRUE(dqn.replay().done(4));
  EXPECT_EQ(dqn.replay().next_state(3)[0], 12.0f);
  EXPECT_EQ(dqn.env_steps(), 5);
  // An episode the caller lets go on and then ends: EndEpisode truncates at the last step.
  step(20, 1, false, false);
  step(21, 2, false, false);
  ASSERT_EQ(dqn.replay().size(), 6);
  dqn.EndEpisode();
  ASSERT_EQ(dqn.replay().size(), 7);
  EXPECT_FLOAT_EQ(dqn.replay().reward(6), 2);
  EXPECT_EQ(dqn.replay().next_state(6)[0], 22.0f);
  EXPECT_FALSE(dqn.replay().done(6));
  EXPECT_FLOAT_EQ(dqn.replay().discount(6), 0.9f);
  EXPECT_EQ(dqn.env_steps(), 7);
  dqn.EndEpisode();
  EXPECT_EQ(dqn.replay().size(), 7) << "nothing held, nothing to end";
}

TEST(DqnTest, LearningRateFollowsTheScheduleIntoAdam) {
  DqnConfig c = SmallConfig();
  c.lr_schedule = "linear";
  c.lr = 1e-2;
  c.lr_end = 1e-12;
  c.lr_decay_steps = 100;
  c.learning_starts = c.batch_size;
  Dqn dqn(kStateDim, kActions, c, 5);
  EXPECT_DOUBLE_EQ(dqn.learning_rate(), 1e-2);
  Drive(dqn, 50, 9);
  EXPECT_DOUBLE_EQ(dqn.learning_rate(), 1e-2 + (1e-12 - 1e-2) * 0.5);
  Drive(dqn, 60, 10);
  EXPECT_DOUBLE_EQ(dqn.learning_rate(), 1e-12);
  // At the end of the schedule Adam's steps are 1e-12 each: 20 updates leave the weights within
  // 1e-10, where the constant rate moves them by more than 1e-4.
  DqnConfig constant = c;
  constant.lr_schedule = "constant";
  Dqn moving(kStateDim, kActions, constant, 5);
  Drive(moving, 110, 9);
  const std::vector<float> frozen_before = Params(dqn.online());
  const std::vector<float> moving_before = Params(moving.online());
  Drive(dqn, 20, 11);
  Drive(moving, 20, 11);
  double frozen_change = 0, moving_change = 0;
  for (std::size_t i = 0; i < frozen_before.size(); ++i) {
    frozen_change =
        std::max<double>(frozen_change, std::abs(dqn.online().parameters()[i] - frozen_before[i]));
    moving_change = std::max<double>(moving_change,
                                     std::abs(moving.online().parameters()[i] - moving_before[i]));
  }
  EXPECT_LT(frozen_change, 1e-10);
  EXPECT_GT(moving_change, 1e-4);
}

TEST(DqnTest, AverageMovesByTauAndActsGreedily) {
  DqnConfig c = SmallConfig();
  c.average_tau = 0.25;
  c.learning_starts = c.batch_size;
  Dqn dqn(kStateDim, kActions, c, 5);
  const std::vector<float> start = Params(dqn.online());
  EXPECT_EQ(Params(dqn.greedy()), start) << "the average starts at the online weights";
  Drive(dqn, c.batch_size, 9);  // exactly one update
  ASSERT_EQ(dqn.updates(), 1);
  const std::vector<float> after_one = Params(dqn.online());
  std::vector<float> expected(start.size());
  for (std::size_t i = 0; i < start.size(); ++i) {
    expected[i] = 0.75f * start[i] + 0.25f * after_one[i];
    ASSERT_NEAR(dqn.greedy().parameters()[i], expected[i], 1e-6f) << i;
  }
  Drive(dqn, 1, 10);  // the second update
  const std::vector<float> after_two = Params(dqn.online());
  for (std::size_t i = 0; i < start.size(); ++i) {
    ASSERT_NEAR(dqn.greedy().parameters()[i], 0.75f * expected[i] + 0.25f * after_two[i], 1e-6f);
  }
  EXPECT_NE(Params(dqn.greedy()), after_two);
  // ActGreedy and QValues read the average, Act's exploitation the online network.
  const std::vector<float> probe{0.1f, -0.4f, 0.9f, 0.0f, 2.0f};
  Dqn::Network::Workspace ws = dqn.greedy().MakeWorkspace(1);
  const auto& q =
      dqn.greedy().Forward(Eigen::Map<const Dqn::Network::Matrix>(probe.data(), kStateDim, 1), ws);
  const std::vector<float> q_average(q.data(), q.data() + kActions);
  EXPECT_EQ(dqn.QValues(probe), q_average);
  EXPECT_EQ(dqn.ActGreedy(probe),
            std::max_element(q_average.begin(), q_average.end()) - q_average.begin());
  // Without averaging the greedy network is the online one.
  Dqn plain(kStateDim, kActions, SmallConfig(), 5);
  EXPECT_EQ(&plain.greedy(), &plain.online());
}

TEST(DqnCheckpointTest, RoundTripKeepsHeldStepsAndAverage) {
  DqnConfig c = SmallConfig();
  c.n_step = 4;
  c.average_tau = 0.05;
  c.lr_schedule = "cosine";
  c.lr_decay_steps = 500;
  Dqn dqn(kStateDim, kActions, c, 17);
  // Mid-episode: Drive's episodes end at random, so step until some steps are held.
  Drive(dqn, 150, 5);
  std::vector<float> s(kStateDim, 0.2f), s_next(kStateDim, 0.3f);
  while (dqn.n_step().held() < 2) dqn.Remember(s, 1, 0.5f, s_next, false, false);
  const std::string path = TempPath("settling.ckpt");
  dqn.Save(path, /*include_replay=*/true);
  Dqn loaded = Dqn::Load(path);
  EXPECT_EQ(loaded.config(), c);
  EXPECT_EQ(loaded.n_step().held(), dqn.n_step().held());
  EXPECT_EQ(loaded.n_step().held_rewards(), dqn.n_step().held_rewards());
  EXPECT_EQ(Params(loaded.greedy()), Params(dqn.greedy()));
  EXPECT_NE(Params(loaded.greedy()), Params(loaded.online()));
  EXPECT_EQ(loaded.learning_rate(), dqn.learning_rate());
  for (int i = 0; i < dqn.replay().size(); ++i) {
    ASSERT_EQ(loaded.replay().discount(i), dqn.replay().discount(i)) << i;
  }
  // The same held steps, replay, generator and moments: the next 40 steps match bit for bit.
  Drive(dqn, 40, 6);
  Drive(loaded, 40, 6);
  EXPECT_EQ(Params(loaded.online()), Params(dqn.online()));
  EXPECT_EQ(Params(loaded.greedy()), Params(dqn.greedy()));
  std::filesystem::remove(path);
}

// tests/agent/fixtures/dqn_v1.ckpt was written by the version-1 learner (gaitlab 0762407): a
// Dqn(5, 4, SmallConfig(), seed 17) after Drive(dqn, 120, 5), with its replay memory.
TEST(DqnCheckpointTest, ReadsVersionOne) {
  const std::string v1 = std::string(GAITLAB_SOURCE_DIR) + "/tests/agent/fixtures/dqn_v1.ckpt";
  const std::vector<std::uint8_t> bytes = ReadBytes(v1);
  ASSERT_GT(bytes.size(), 12u);
  ASSERT_EQ(bytes[8], 1) << "the fixture is a version-1 file";
  const Dqn old = Dqn::Load(v1);
  EXPECT_EQ(old.config(), SmallConfig()) << "the keys added in version 2 read as their defaults";
  EXPECT_EQ(old.extra(), "written by the version 1 format (gaitlab 0762407)");
  EXPECT_EQ(old.env_steps(), 120);
  EXPECT_EQ(old.n_step().held(), 0);
  EXPECT_EQ(&old.greedy(), &old.online());
  ASSERT_EQ(old.replay().size(), 120);
  // The transitions are Drive's (its states, rewards and ends come from its own generator), each a
  // one-step transition discounted by γ.
  std::mt19937_64 rng(5);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> s(kStateDim), s_next(kStateDim);
  for (float& x : s) x = normal(rng);
  for (int i = 0; i < 120; ++i) {
    for (float& x : s_next) x = normal(rng);
    const float r = normal(rng);
    const bool done = std::uniform_int_distribution<int>(0, 9)(rng) == 0;
    // The generator's draws within a few ulp: the normal distribution is compiled into each
    // translation unit and rounds a little differently here than in the program that wrote it.
    for (int d = 0; d < kStateDim; ++d) {
      ASSERT_NEAR(old.replay().state(i)[d], s[d], 1e-5f) << i;
      ASSERT_NEAR(old.replay().next_state(i)[d], s_next[d], 1e-5f) << i;
    }
    ASSERT_NEAR(old.replay().reward(i), r, 1e-5f) << i;
    ASSERT_EQ(old.replay().done(i), done) << i;
    ASSERT_EQ(old.replay().discount(i), static_cast<float>(0.97)) << i;
    s = s_next;
  }
  // Today's learner with the default settling keys is version 1's: the same seed and steps give
  // the file's network (within the float noise of those draws).
  Dqn fresh(kStateDim, kActions, SmallConfig(), 17);
  Drive(fresh, 120, 5);
  const std::vector<float> probe{0.1f, -0.4f, 0.9f, 0.0f, 2.0f};
  const std::vector<float> q_old = old.QValues(probe), q_fresh = fresh.QValues(probe);
  for (int a = 0; a < kActions; ++a) EXPECT_NEAR(q_old[a], q_fresh[a], 1e-4f) << a;
  // Written again it is a version-2 file holding the same learner.
  const std::string path = TempPath("v1_to_v2.ckpt");
  old.Save(path, true, old.extra());
  ASSERT_EQ(ReadBytes(path)[8], kCheckpointVersion);
  const Dqn again = Dqn::Load(path);
  EXPECT_EQ(again.QValues(probe), q_old);
  EXPECT_EQ(again.replay().size(), 120);
  std::filesystem::remove(path);
  // The reference run's policy (assets/reference_run) is a version-1 file too.
  const Dqn reference =
      Dqn::Load(std::string(GAITLAB_SOURCE_DIR) + "/assets/reference_run/policy.ckpt");
  EXPECT_EQ(reference.config().n_step, 1);
}

TEST(DqnCheckpointTest, RoundTripGivesIdenticalQAndNextUpdate) {
  DqnConfig c = SmallConfig();
  c.epsilon_decay = "exponential";
  Dqn dqn(kStateDim, kActions, c, 17);
  Drive(dqn, 200, 5);
  const std::string path = TempPath("roundtrip.ckpt");
  dqn.Save(path, /*include_replay=*/true, "attempt=12;best=0.8");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  Dqn loaded = Dqn::Load(path);
  EXPECT_EQ(loaded.extra(), "attempt=12;best=0.8");
  EXPECT_EQ(loaded.config(), dqn.config());
  EXPECT_EQ(loaded.env_steps(), dqn.env_steps());
  EXPECT_EQ(loaded.updates(), dqn.updates());
  EXPECT_EQ(loaded.epsilon(), dqn.epsilon());
  EXPECT_EQ(loaded.replay().size(), dqn.replay().size());
  const std::vector<float> probe{0.1f, -0.4f, 0.9f, 0.0f, 2.0f};
  EXPECT_EQ(loaded.QValues(probe), dqn.QValues(probe));  // bit-identical
  EXPECT_EQ(Params(loaded.target()), Params(dqn.target()));
  // The same generator state, replay and Adam moments: the next 20 steps match bit for bit.
  Drive(dqn, 20, 6);
  Drive(loaded, 20, 6);
  EXPECT_EQ(Params(loaded.online()), Params(dqn.online()));
  EXPECT_EQ(loaded.QValues(probe), dqn.QValues(probe));

  // Without the replay memory: same networks, an empty memory.
  dqn.Save(path, /*include_replay=*/false);
  Dqn no_replay = Dqn::Load(path);
  EXPECT_EQ(no_replay.replay().size(), 0);
  EXPECT_EQ(no_replay.QValues(probe), dqn.QValues(probe));
  EXPECT_EQ(no_replay.extra(), "");
  std::filesystem::remove(path);
}

TEST(DqnCheckpointTest, RestoreChecksTheShape) {
  DqnConfig c = SmallConfig();
  Dqn dqn(kStateDim, kActions, c, 17);
  Drive(dqn, 80, 5);
  const std::string path = TempPath("shape.ckpt");
  dqn.Save(path, false);

  Dqn same_shape(kStateDim, kActions, c, 99);
  same_shape.Restore(path);
  const std::vector<float> probe(kStateDim, 0.3f);
  EXPECT_EQ(same_shape.QValues(probe), dqn.QValues(probe));

  DqnConfig wider = c;
  wider.hidden = {32, 8};
  Dqn other(kStateDim, kActions, wider, 99);
  const std::vector<float> before = other.QValues(probe);
  try {
    other.Restore(path);
    FAIL() << "Restore accepted a 5-16-8-4 file into a 5-32-8-4 agent";
  } catch (const CheckpointError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("wrong network shape"), std::string::npos) << msg;
    EXPECT_NE(msg.find("5-16-8-4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("5-32-8-4"), std::string::npos) << msg;
  }
  EXPECT_EQ(other.QValues(probe), before) << "a failed Restore must leave the agent as it was";
  Dqn fewer_actions(kStateDim, kActions - 1, c, 99);
  EXPECT_THROW(fewer_actions.Restore(path), CheckpointError);
  std::filesystem::remove(path);
}

TEST(DqnCheckpointTest, EachFaultHasItsOwnMessage) {
  Dqn dqn(kStateDim, kActions, SmallConfig(), 17);
  Drive(dqn, 100, 5);
  const std::string path = TempPath("fault.ckpt");
  dqn.Save(path, true, "extra");
  const std::vector<std::uint8_t> good = ReadBytes(path);
  ASSERT_NO_THROW(Dqn::Load(path));

  auto expect_fault = [&](const std::vector<std::uint8_t>& bytes, const std::string& fault) {
    WriteBytes(path, bytes);
    const std::string msg = LoadError(path);
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(fault), std::string::npos) << "expected '" << fault << "' in: " << msg;
  };
  std::vector<std::uint8_t> flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  expect_fault(flipped, "corrupted (CRC-32 mismatch");
  std::vector<std::uint8_t> truncated(good.begin(), good.begin() + good.size() / 3);
  expect_fault(truncated, "truncated");
  expect_fault(std::vector<std::uint8_t>(good.begin(), good.begin() + 10), "truncated");
  std::vector<std::uint8_t> version = good;
  version[8] = 7;  // the u32 version follows the 8-byte magic
  expect_fault(version, "wrong format version 7 (this build reads versions 1 to 2)");
  version[8] = 0;
  expect_fault(version, "wrong format version 0");
  // A well-formed file (valid CRC) whose stored shape disagrees with its parameter arrays: the
  // first hidden width (after the 20-byte header, state_dim, num_actions and the u64 layer count)
  // changed from 16 to 17, the CRC recomputed.
  std::vector<std::uint8_t> shape = good;
  constexpr std::size_t kFirstHidden = 20 + 4 + 4 + 8;
  ASSERT_EQ(shape[kFirstHidden], 16);
  shape[kFirstHidden] = 17;
  const std::uint32_t crc =
      Crc32(std::span<const std::uint8_t>(shape).first(shape.size() - sizeof(std::uint32_t)));
  std::memcpy(shape.data() + shape.size() - sizeof(crc), &crc, sizeof(crc));
  expect_fault(shape, "wrong network shape (the online network holds 268 values");
  std::vector<std::uint8_t> magic = good;
  magic[0] = 'X';
  expect_fault(magic, "bad magic");
  std::filesystem::remove(path);
  EXPECT_NE(LoadError(path).find("No such file"), std::string::npos);
}

}  // namespace
}  // namespace agent
