#pragma once
/// What each command hands its live page (app/live/live_server.h): an evaluation's cycles and
/// frames, the real limb's signals after each control step, and the emulated motors' traffic. All
/// of it runs on the command's own thread and only publishes.

#include <array>
#include <chrono>
#include <memory>
#include <optional>

#include "app/lab/evaluate.h"
#include "app/lab/experiment.h"
#include "app/live/live_server.h"
#include "hw/can_bus.h"

namespace hw {
class CanLimb;
}  // namespace hw

namespace app::lab {

/// `inner`, publishing each step's frame and each cycle's tracking to `live`.
ControllerStep WatchEvaluation(live::LiveServer& live, ControllerStep inner);

/// `inner` on the real limb, publishing after each control step the limb's signals (command and
/// measurement joint side, torques, the step's jitter and latency, what the safety layer did), the
/// frame and each cycle's tracking. Under --step (`step_mode`) the state says that it waits.
ControllerStep WatchRealLimb(live::LiveServer& live, const hw::CanLimb& limb, ControllerStep inner,
                             bool step_mode);

/// A bus decorator for `gaitlab emulate --live`: the commands the motors receive and the replies
/// they send, joint side, as the page's samples (one per round of commands, when every motor
/// answered or a period passed), and the measured posture as its frame.
class LiveBus final : public hw::CanBus {
 public:
  /// `live` must outlive the bus.
  LiveBus(std::unique_ptr<hw::CanBus> inner, live::LiveServer& live,
          const ExperimentConfig& config);

  bool Send(const hw::CanFrame& frame) override;
  bool SendBatch(std::span<const hw::CanFrame> frames) override;
  std::optional<hw::CanFrame> Receive(std::chrono::nanoseconds timeout) override;
  hw::BusState state() const override { return inner_->state(); }
  const hw::BusCounters& counters() const override { return inner_->counters(); }
  const std::string& last_error() const override { return inner_->last_error(); }
  const std::string& name() const override { return inner_->name(); }
  std::vector<hw::RawWrite> PrepareRawWrites(std::span<const hw::CanFrame> frames) const override {
    return inner_->PrepareRawWrites(frames);
  }

 private:
  using Clock = std::chrono::steady_clock;
  int JointOf(uint32_t can_id) const;
  void SeeCommand(const hw::CanFrame& frame, Clock::time_point now);
  void SeeReply(const hw::CanFrame& frame, Clock::time_point now);
  void PublishRound();
  void PublishPosture(const live::LiveSample& s);
  void PublishMotorState();

  std::unique_ptr<hw::CanBus> inner_;
  live::LiveServer& live_;
  ExperimentConfig config_;
  std::vector<render::GaitPoint> gait_;
  std::optional<Clock::time_point> first_frame_;
  bool round_open_ = false;
  std::optional<Clock::time_point> round_start_, previous_round_start_;
  std::array<Clock::time_point, 3> command_time_{};
  std::array<bool, 3> awaiting_{};
  std::array<bool, 3> replied_{};
  std::array<double, 3> latency_ms_{};
  std::optional<Clock::time_point> last_command_;
  live::LiveSample sample_;  // the latest command and reply of each motor
  bool limp_published_ = false;
  bool new_trail_ = true;
  bool gait_sent_ = false;
  Clock::time_point last_idle_frame_{};
};

}  // namespace app::lab
