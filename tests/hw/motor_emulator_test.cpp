#include "hw/motor_emulator.h"

#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include "hw/mit_protocol.h"
#include "hw/realtime.h"

#include "tests/hw/rig.h"

namespace hw::testing {
namespace {

using std::chrono::milliseconds;

const sim2d::MotorRanges kAk;
const double kTorqueStep = 36.0 / 4095.0;
const double kPositionStep = 25.0 / 65535.0;

CanFrame Special(uint32_t id, MitSpecial special) {
  const auto b = SpecialFrameBytes(special);
  return MakeFrame(id, {b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]});
}

CanFrame Command(uint32_t id, const MitCommand& c) {
  const auto b = PackCommand(c, kAk);
  return MakeFrame(id, {b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]});
}

// Sends `frame` and returns the reply (nullopt if none within `wait`).
std::optional<MitReply> Ask(CanBus& bus, const CanFrame& frame,
                            milliseconds wait = milliseconds(200)) {
  bus.Send(frame);
  const auto reply = bus.Receive(wait);
  if (!reply) return std::nullopt;
  EXPECT_EQ(reply->can_id(), 0u);  // replies go to the master id
  return UnpackReply(std::span(reply->data.data(), reply->len), kAk);
}

TEST(MotorEmulatorTest, RepliesToEveryFrameWithTheLimbsState) {
  Rig rig(EmulatorConfig{}, Rig::Transport::kMemory);
  CanBus& bus = *rig.limb_bus;
  for (uint32_t id = 1; id <= 3; ++id) {
    const auto r = Ask(bus, Special(id, MitSpecial::kEnterMotorMode));
    ASSERT_TRUE(r.has_value()) << id;
    EXPECT_EQ(r->motor_id, id);
    // Just posed at the clear pose; limp for only a few ms.
    EXPECT_NEAR(r->p_rad, ClearPose()[id - 1], 2 * kDeg);
    ASSERT_TRUE(r->temperature_c.has_value());
    EXPECT_EQ(*r->temperature_c, 30);
    EXPECT_EQ(*r->error_code, 0);
  }
  // A command is answered too; a frame for a motor that does not exist is not.
  EXPECT_TRUE(Ask(bus, Command(2, MitCommand{0, 0, 0, 1.0, 0})).has_value());
  EXPECT_FALSE(Ask(bus, Command(7, MitCommand{}), milliseconds(30)).has_value());
  EXPECT_FALSE(Ask(bus, MakeFrame(1, {1, 2, 3}), milliseconds(30)).has_value());
  rig.StopEmulator();
  const EmulatorCounters c = rig.emulator->counters();
  EXPECT_EQ(c.specials, 3u);
  EXPECT_EQ(c.commands_applied, 1u);
  EXPECT_EQ(c.frames_ignored, 2u);
  EXPECT_EQ(c.replies_sent, 4u);
  EXPECT_GT(c.ticks, 0u);
}

// The motor's torque law acts on the joint: a pure feed-forward torque is what the motor applies
// and reports (kp = kd = 0), and outside motor mode a command does nothing.
TEST(MotorEmulatorTest, AppliesTheTorqueLawOnlyInMotorMode) {
  Rig rig(EmulatorConfig{}, Rig::Transport::kMemory);
  CanBus& bus = *rig.limb_bus;
  const MitCommand push{0.0, 0.0, 0.0, 0.0, 1.5};
  Ask(bus, Command(3, push));  // not in motor mode: ignored
  EXPECT_EQ(rig.emulator->counters().commands_applied, 0u);
  ASSERT_TRUE(Ask(bus, Special(3, MitSpecial::kEnterMotorMode)));
  std::optional<MitReply> r;
  for (int k = 0; k < 5; ++k) {  // keep it alive over a few ticks
    r = Ask(bus, Command(3, push));
    std::this_thread::sleep_for(milliseconds(10));
  }
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->tau_nm, 1.5, 2 * kTorqueStep);
  const auto applied = rig.emulator->commands()[2];
  EXPECT_NEAR(applied.tau_ff_nm, 1.5, kTorqueStep);
  EXPECT_EQ(applied.kp_nm_per_rad, 0.0);
  // Exit motor mode: limp, and the reported torque falls back to zero after the next tick.
  Ask(bus, Special(3, MitSpecial::kExitMotorMode));
  std::this_thread::sleep_for(milliseconds(25));
  r = Ask(bus, Command(3, push));
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->tau_nm, 0.0, kTorqueStep);
  EXPECT_FALSE(rig.emulator->motor_mode()[2]);
}

TEST(MotorEmulatorTest, GoesLimpWithoutCommands) {
  EmulatorConfig config;
  config.limp_timeout_s = 0.025;
  Rig rig(config, Rig::Transport::kMemory);
  CanBus& bus = *rig.limb_bus;
  Ask(bus, Special(1, MitSpecial::kEnterMotorMode));
  Ask(bus, Command(1, MitCommand{ClearPose()[0], 0.0, 20.0, 1.0, 0.5}));
  EXPECT_EQ(rig.emulator->commands()[0].kp_nm_per_rad > 0, true);
  std::this_thread::sleep_for(milliseconds(60));  // > 25 ms + one tick
  const auto limp = rig.emulator->commands()[0];
  EXPECT_EQ(limp.kp_nm_per_rad, 0.0);
  EXPECT_EQ(limp.kd_nm_s_per_rad, 0.0);
  EXPECT_EQ(limp.tau_ff_nm, 0.0);
  EXPECT_EQ(rig.emulator->counters().limp_events, 1u);
  EXPECT_TRUE(rig.emulator->motor_mode()[0]);  // still in motor mode, just without a command
}

// A starved emulator (another thread holds its CPU) measures how far behind the wall clock its
// ticks ran, logs it and counts it: the limb's stale-feedback stop then has a why beside it.
// The emulator thread inherits this thread's CPU mask: both are pinned to one CPU, where a
// SCHED_FIFO busy loop takes it for 60 ms.
TEST(MotorEmulatorTest, AStarvedEmulatorMeasuresAndLogsItsLag) {
  cpu_set_t all;
  ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof all, &all), 0);
  int cpu = 0;
  while (!CPU_ISSET(cpu, &all)) ++cpu;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  ASSERT_EQ(pthread_setaffinity_np(pthread_self(), sizeof one, &one), 0);
  sim2d::testing::JointPlant sim(sim2d::SimConfig{}, sim2d::LimbConfig{}, sim2d::LoadConfig{},
                                 sim2d::TerrainConfig{}, sim2d::MotorConfig{},
                                 MakeMotorProtocol(MotorBusConfig{}, sim2d::MotorConfig{}));
  sim.Reset(ClearPose());
  MotorEmulator emulator(EmulatorConfig{}, MotorBusConfig{}, sim);
  std::mutex mutex;
  std::vector<std::string> lines;
  emulator.SetLagSink([&](const std::string& line) {
    std::lock_guard lock(mutex);
    lines.push_back(line);
  });
  auto [limb_end, motor_end] = MakeMemoryBusPair();
  std::string hog_error;
  {
    EmulatorThread thread(emulator, *motor_end, /*realtime_priority=*/0);
    std::this_thread::sleep_for(milliseconds(30));
    EXPECT_EQ(thread.scheduling(), "default");
    std::thread hog([&] {
      hog_error = RequestRealtimeScheduling(kTestRealtimePriority, /*lock_memory=*/false);
      if (!hog_error.empty()) return;
      const auto end = Clock::now() + milliseconds(60);
      while (Clock::now() < end) {
      }
    });
    hog.join();
    std::this_thread::sleep_for(milliseconds(30));
    thread.Stop();
  }
  ASSERT_EQ(pthread_setaffinity_np(pthread_self(), sizeof all, &all), 0);
  if (!hog_error.empty()) GTEST_SKIP() << "no SCHED_FIFO to starve it with: " << hog_error;
  const EmulatorCounters c = emulator.counters();
  std::printf("[lag] longest lag %.1f ms, %llu ticks over 5 ms; %s\n", c.max_lag_s * 1e3,
              static_cast<unsigned long long>(c.lagged_ticks),
              lines.empty() ? "(no line)" : lines.front().c_str());
  EXPECT_GE(c.max_lag_s, 0.040);
  EXPECT_GE(c.lagged_ticks, 1u);
  ASSERT_EQ(lines.size(), 1u);  // at most one line a second
  EXPECT_NE(lines[0].find("behind the wall clock"), std::string::npos) << lines[0];
}

TEST(MotorEmulatorTest, SetZeroRezeroesThePosition) {
  Rig rig(EmulatorConfig{}, Rig::Transport::kMemory);
  CanBus& bus = *rig.limb_bus;
  const auto before = Ask(bus, Special(2, MitSpecial::kEnterMotorMode));
  ASSERT_TRUE(before.has_value());
  EXPECT_LT(before->p_rad, -1.0);  // J2 at −90°
  const auto after = Ask(bus, Special(2, MitSpecial::kSetZero));
  ASSERT_TRUE(after.has_value());
  EXPECT_NEAR(after->p_rad, 0.0, 2 * kDeg + kPositionStep);
}

TEST(MotorEmulatorTest, FaultsAreInjectedAndCounted) {
  {
    EmulatorConfig config;
    config.drop_probability = 1.0;
    Rig rig(config, Rig::Transport::kMemory);
    EXPECT_FALSE(Ask(*rig.limb_bus, Special(1, MitSpecial::kEnterMotorMode), milliseconds(30)));
    EXPECT_FALSE(rig.emulator->motor_mode()[0]);  // a dropped frame has no effect
    EXPECT_EQ(rig.emulator->counters().dropped, 1u);
  }
  {
    EmulatorConfig config;
    config.garble_probability = 1.0;
    Rig rig(config, Rig::Transport::kMemory);
    int differs = 0;
    for (int k = 0; k < 20; ++k) {
      rig.limb_bus->Send(Special(1, MitSpecial::kEnterMotorMode));
      const auto f = rig.limb_bus->Receive(milliseconds(200));
      ASSERT_TRUE(f.has_value());
      // An honest reply is 8 bytes with id 1 at a position near the pose; garbled ones are not.
      const auto r = UnpackReply(std::span(f->data.data(), f->len), kAk);
      if (f->len != 8 || !r || r->motor_id != 1 || std::abs(r->p_rad - ClearPose()[0]) > 0.1 ||
          std::abs(r->v_rad_s) > 1.0 || std::abs(r->tau_nm) > 1.0) {
        ++differs;
      }
    }
    EXPECT_EQ(rig.emulator->counters().garbled, 20u);
    // A flipped low bit can leave a reply plausible; most garbling shows.
    EXPECT_GE(differs, 10);
  }
  {
    EmulatorConfig config;
    config.delay_ms = 20.0;
    Rig rig(config, Rig::Transport::kMemory);
    const Clock::time_point sent = Clock::now();
    rig.limb_bus->Send(Special(1, MitSpecial::kEnterMotorMode));
    ASSERT_TRUE(rig.limb_bus->Receive(milliseconds(500)).has_value());
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
    EXPECT_GE(ms, 20.0);
    EXPECT_LE(ms, 20.0 + 15.0);
  }
  {
    EmulatorConfig config;
    config.silent_after_s = 0.05;
    config.silent_joint = 3;
    Rig rig(config, Rig::Transport::kMemory);
    EXPECT_TRUE(Ask(*rig.limb_bus, Special(3, MitSpecial::kEnterMotorMode)));
    std::this_thread::sleep_for(milliseconds(60));
    EXPECT_FALSE(Ask(*rig.limb_bus, Special(3, MitSpecial::kEnterMotorMode), milliseconds(30)));
    EXPECT_TRUE(Ask(*rig.limb_bus, Special(1, MitSpecial::kEnterMotorMode)));  // only J3 is silent
    EXPECT_EQ(rig.emulator->counters().silenced, 1u);
  }
}

// The fault generator is seeded: the same seed and frame sequence drop the same frames.
TEST(MotorEmulatorTest, FaultsAreDeterministicForASeed) {
  auto dropped_pattern = [](uint64_t seed) {
    EmulatorConfig config;
    config.drop_probability = 0.5;
    config.seed = seed;
    Rig rig(config, Rig::Transport::kMemory);
    std::vector<bool> answered;
    for (int k = 0; k < 24; ++k) {
      answered.push_back(
          Ask(*rig.limb_bus, Special(1, MitSpecial::kExitMotorMode), milliseconds(40)).has_value());
    }
    return answered;
  };
  const auto a = dropped_pattern(3);
  EXPECT_EQ(a, dropped_pattern(3));
  EXPECT_NE(a, dropped_pattern(4));
}

// A protocol with cyclic feedback answers no frame: each enabled motor reports its reading once
// per tick on its own, a disabled one stays quiet.
TEST(MotorEmulatorTest, CyclicFeedbackComesFromEnabledMotorsOnly) {
  Rig rig(EmulatorConfig{}, Rig::Transport::kMemory, ClearPose(), kTestRealtimePriority, {},
          ProtocolKind::kTestCyclic);
  CanBus& bus = *rig.limb_bus;
  const MotorProtocol& protocol = rig.emulator->protocol();
  ASSERT_EQ(protocol.feedback_mode(), FeedbackMode::kCyclic);
  bus.SendBatch(protocol.EnableFrames(1));  // J2 only
  std::array<int, 3> readings{};
  const Clock::time_point end = Clock::now() + milliseconds(200);
  while (Clock::now() < end) {
    const std::optional<CanFrame> frame = bus.Receive(milliseconds(20));
    if (!frame) continue;
    const Feedback feedback = protocol.Decode(*frame);
    ASSERT_EQ(feedback.kind, Feedback::Kind::kReading);
    // Limp (no command yet), the joint sags from where it was posed.
    if (readings[feedback.joint]++ == 0) {
      EXPECT_NEAR(feedback.reading.q_rad, ClearPose()[feedback.joint], 2 * kDeg);
    }
  }
  rig.StopEmulator();
  // 200 ms of 10 ms ticks (the rig's simulation period): fewer on a loaded machine, and a tick
  // or two more where the schedule catches up.
  EXPECT_GE(readings[1], 10);
  EXPECT_LE(readings[1], 22);
  EXPECT_EQ(readings[0], 0);
  EXPECT_EQ(readings[2], 0);
  // The emulator went on reporting until it stopped.
  EXPECT_GE(rig.emulator->counters().replies_sent, static_cast<uint64_t>(readings[1]));
}

}  // namespace
}  // namespace hw::testing
