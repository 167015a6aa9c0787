#include "app/lab/live_feeds.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "hw/can_limb.h"
#include "hw/motor_protocol.h"
#include "sim2d/gait.h"
#include "sim2d/kinematics.h"
#include "sim2d/motor.h"

namespace app::lab {
namespace {

constexpr double kMm = 1000.0;
constexpr double kMs = 1000.0;
// How often an idle emulator shows the limb's resting posture.
constexpr auto kIdleFramePeriod = std::chrono::milliseconds(100);

/// One cycle's tracking as its steps come.
struct CycleMeter {
  int number = 1;
  int steps = 0;
  double sum_sq_m2 = 0.0;
  double max_m = 0.0;

  /// Counts step `r`; at a cycle's end publishes it and starts the next.
  void Add(live::LiveServer& live, const sim2d::StepResult& r) {
    ++steps;
    sum_sq_m2 += r.info.path_err_m * r.info.path_err_m;
    max_m = std::max(max_m, r.info.path_err_m);
    if (!r.done()) return;
    live.PublishCycle(
        {number, r.info.cycle_completed, steps, std::sqrt(sum_sq_m2 / steps) * kMm, max_m * kMm});
    *this = CycleMeter{number + 1};
  }
};

std::string JointNames(std::uint8_t bits) {
  std::string names;
  for (int j = 0; j < 3; ++j) {
    if (bits & (1 << j)) names += (names.empty() ? "J" : ", J") + std::to_string(j + 1);
  }
  return names;
}

}  // namespace

ControllerStep WatchEvaluation(live::LiveServer& live, ControllerStep inner) {
  auto meter = std::make_shared<CycleMeter>();
  return [&live, inner = std::move(inner), meter](sim2d::TrackingEnv& env,
                                                  const Eigen::VectorXd& state) {
    const sim2d::StepResult r = inner(env, state);
    live.PublishEnvFrame(env, r, meter->number);
    meter->Add(live, r);
    return r;
  };
}

ControllerStep WatchRealLimb(live::LiveServer& live, const hw::CanLimb& limb, ControllerStep inner,
                             bool step_mode) {
  // What the limb had counted before this step, to tell what this step added.
  struct Seen {
    std::size_t jitter = 0;
    std::size_t latency = 0;
    std::uint64_t missed = 0;
    std::array<std::uint64_t, 3> suppressed{};
    long long steps = 0;
    CycleMeter cycle;
  };
  auto seen = std::make_shared<Seen>();
  return [&live, &limb, inner = std::move(inner), seen, step_mode](sim2d::TrackingEnv& env,
                                                                   const Eigen::VectorXd& state) {
    Seen& s = *seen;
    if (step_mode) {
      // The limb is about to wait for a person: the page must say so now, not at the next step.
      live.PublishStatus("waiting for STEP", "step " + std::to_string(s.steps + 1) +
                                                 ": press STEP (or Enter); the limb holds");
      live.Flush();
    }
    const sim2d::StepResult r = inner(env, state);
    if (s.steps++ == 0 || step_mode) live.PublishStatus("running", "the policy drives the limb");

    const sim2d::LimbState& m = limb.state();
    const hw::CanLimbCounters& c = limb.counters();
    live::LiveSample sample;
    sample.t_s = m.t_s;
    for (int j = 0; j < 3; ++j) {
      sample.omega_cmd_rad_s[j] = limb.safe_omega_rad_s()[j];
      sample.omega_rad_s[j] = m.omega_rad_s[j];
      sample.q_cmd_rad[j] = limb.last_commands()[j].p_ref_rad;
      sample.q_rad[j] = m.q_rad[j];
      sample.tau_nm[j] = m.tau_nm[j];
      if (c.limit_suppressions[j] > s.suppressed[j]) sample.joints |= 1 << j;
      s.suppressed[j] = c.limit_suppressions[j];
    }
    const std::vector<double>& jitter = limb.timing().jitter_samples_s();
    if (jitter.size() > s.jitter) sample.jitter_ms = jitter.back() * kMs;
    s.jitter = jitter.size();
    const std::vector<double>& latency = limb.timing().latency_samples_s();
    if (latency.size() > s.latency) {
      sample.latency_ms =
          *std::max_element(latency.begin() + static_cast<long>(s.latency), latency.end()) * kMs;
    }
    s.latency = latency.size();
    if (sample.joints != 0) {
      sample.safety = live::LiveSafety::kSoftLimit;
    } else if (c.replies_missed > s.missed) {
      sample.safety = live::LiveSafety::kFeedbackLate;
    }
    s.missed = c.replies_missed;
    sample.motor_mode = limb.in_motor_mode() ? 0b111 : 0;
    live.PublishSample(sample);
    live.PublishEnvFrame(env, r, s.cycle.number);
    s.cycle.Add(live, r);
    return r;
  };
}

LiveBus::LiveBus(std::unique_ptr<hw::CanBus> inner, live::LiveServer& live,
                 const ExperimentConfig& config)
    : inner_(std::move(inner)),
      live_(live),
      config_(config),
      protocol_(hw::MakeMotorProtocol(config.real.bus, config.motor)) {
  // The gait the limb will be driven along, drawn under the measured posture.
  const sim2d::Gait gait(config.task.gait);
  for (std::size_t i = 0; i < gait.points().size(); ++i) {
    render::GaitPoint g;
    g.point = static_cast<int>(i);
    g.p_W = {gait.points()[i].p_W_m.x(), gait.points()[i].p_W_m.y()};
    g.stance = gait.points()[i].phase == sim2d::Phase::kStance;
    gait_.push_back(g);
  }
}

std::optional<hw::CanFrame> LiveBus::Receive(std::chrono::nanoseconds timeout) {
  std::optional<hw::CanFrame> frame = inner_->Receive(timeout);
  const Clock::time_point now = Clock::now();
  if (frame && !frame->error()) SeeCommand(*frame, now);
  // A limb that stopped commanding: the motors go limp (as the emulator does).
  const auto limp_after = std::chrono::duration<double>(config_.emulator.limp_timeout_s);
  if (last_command_ && !limp_published_ && now - *last_command_ > limp_after) {
    limp_published_ = true;
    PublishMotorState();
  }
  // While no commands come, a page that opens still sees where the limb rests (a frame period
  // apart: PublishFrame keeps every step it is given).
  if (!frame && last_command_ && now - *last_command_ > limp_after &&
      now - last_idle_frame_ > kIdleFramePeriod) {
    last_idle_frame_ = now;
    PublishPosture(sample_);
  }
  return frame;
}

bool LiveBus::Send(const hw::CanFrame& frame) {
  const bool ok = inner_->Send(frame);
  if (ok) SeeReply(frame, Clock::now());
  return ok;
}

bool LiveBus::SendBatch(std::span<const hw::CanFrame> frames) {
  const bool ok = inner_->SendBatch(frames);
  const Clock::time_point now = Clock::now();
  if (ok) {
    for (const hw::CanFrame& f : frames) SeeReply(f, now);
  }
  return ok;
}

void LiveBus::SeeCommand(const hw::CanFrame& frame, Clock::time_point now) {
  const hw::MotorRequest request = protocol_->DecodeRequest(frame);
  using Kind = hw::MotorRequest::Kind;
  if (request.kind == Kind::kNone || request.kind == Kind::kMalformed) return;
  const int j = request.joint;
  if (!first_frame_) first_frame_ = now;
  if (request.kind != Kind::kCommand) {
    if (request.kind == Kind::kEnable) {
      sample_.motor_mode |= 1 << j;
      new_trail_ = true;
    }
    if (request.kind == Kind::kDisable) sample_.motor_mode &= ~(1 << j);
    PublishMotorState();
    return;
  }
  const sim2d::ImpedanceCommand& c = request.command;
  // A command to a motor already commanded this round begins the next round.
  if (!round_open_ || awaiting_[j] || replied_[j]) {
    if (round_open_) PublishRound();
    previous_round_start_ = round_start_;
    round_start_ = now;
    round_open_ = true;
    awaiting_ = {};
  }
  sample_.omega_cmd_rad_s[j] = c.omega_ref_rad_s;
  sample_.q_cmd_rad[j] = c.p_ref_rad;
  command_time_[j] = now;
  awaiting_[j] = true;
  last_command_ = now;
  if (limp_published_) {
    limp_published_ = false;
    PublishMotorState();
  }
}

void LiveBus::SeeReply(const hw::CanFrame& frame, Clock::time_point now) {
  const hw::Feedback feedback = protocol_->Decode(frame);
  const int j = feedback.joint;
  // A drive that sends its torque apart (ODrive's Get_Iq) updates it alone.
  if (feedback.kind == hw::Feedback::Kind::kTorque) sample_.tau_nm[j] = feedback.reading.tau_nm;
  if (feedback.kind != hw::Feedback::Kind::kReading) return;
  sample_.q_rad[j] = feedback.reading.q_rad;
  sample_.omega_rad_s[j] = feedback.reading.omega_rad_s;
  if (feedback.with_torque) sample_.tau_nm[j] = feedback.reading.tau_nm;
  if (awaiting_[j]) {
    latency_ms_[j] = std::chrono::duration<double, std::milli>(now - command_time_[j]).count();
    awaiting_[j] = false;
    replied_[j] = true;
  }
  if (round_open_ && replied_[0] && replied_[1] && replied_[2]) PublishRound();
}

void LiveBus::PublishRound() {
  if (!round_start_ || !first_frame_) return;
  live::LiveSample s = sample_;
  s.t_s = std::chrono::duration<double>(*round_start_ - *first_frame_).count();
  if (previous_round_start_) {
    s.jitter_ms =
        std::chrono::duration<double, std::milli>(*round_start_ - *previous_round_start_).count() -
        config_.sim.control_period_s * kMs;
  }
  for (int j = 0; j < 3; ++j) {
    if (replied_[j]) {
      s.latency_ms =
          std::isnan(s.latency_ms) ? latency_ms_[j] : std::max(s.latency_ms, latency_ms_[j]);
    }
    // A motor commanded this round that did not answer.
    if (awaiting_[j]) {
      s.safety = live::LiveSafety::kFeedbackLate;
      s.joints |= 1 << j;
    }
  }
  live_.PublishSample(s);
  PublishPosture(s);
  replied_ = {};
  round_open_ = false;
}

void LiveBus::PublishPosture(const live::LiveSample& s) {
  if (!live_.frames_wanted()) return;
  sim2d::JointVector q;
  for (int j = 0; j < 3; ++j) q[j] = s.q_rad[j];
  const sim2d::JointPositions p = sim2d::ForwardKinematics(config_.limb, q);
  render::EvalStep step;
  step.t_s = s.t_s;
  step.target_W = {render::kNaN, render::kNaN};  // the emulator does not know the target
  for (int i = 0; i < 4; ++i) step.joints_W[i] = {p[i].x(), p[i].y()};
  step.tau_nm = s.tau_nm;
  live_.PublishFrame(step, new_trail_, gait_sent_ ? nullptr : &gait_);
  gait_sent_ = true;
  new_trail_ = false;
}

void LiveBus::PublishMotorState() {
  const std::string on = JointNames(sample_.motor_mode);
  if (limp_published_) {
    live_.PublishStatus("limp",
                        "no command for emulator.limp_timeout_s: the motors hold no torque" +
                            (on.empty() ? std::string() : "; in motor mode: " + on));
    return;
  }
  live_.PublishStatus(on.empty() ? "out of motor mode" : "motor mode",
                      on.empty() ? "no motor is in motor mode" : "in motor mode: " + on);
}

}  // namespace app::lab
