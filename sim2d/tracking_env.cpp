#include "sim2d/tracking_env.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "base/demand.h"
#include "sim2d/kinematics.h"

namespace sim2d {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegToRad = kPi / 180.0;
// Home posture solve: Newton steps on the endpoint with the hint pulled through the null space.
constexpr int kHomeIterations = 500;
constexpr double kHomeNullGain = 0.5;
constexpr double kHomeTolerance_m = 1e-6;
constexpr double kHomeConverged_m = 1e-12;
constexpr double kHomeMaxStep_rad = 0.2;
// det(JJᵀ) below this (m⁴) is a stretched or folded limb: no Newton step.
constexpr double kSingularDet_m4 = 1e-12;
// A ramp draw that puts the ramp within the stance clearance of the limb is drawn again.
constexpr int kMaxRampDraws = 32;
// Points sampled along each link when checking that a new ramp does not appear through the limb.
constexpr int kLinkSamples = 8;

TaskConfig Checked(const TaskConfig& task, const LimbConfig& limb, const TerrainConfig& terrain) {
  base::Check(task);
  base::Check(limb, "limb");
  base::Check(terrain, "terrain");
  base::CheckRule([&] { CheckTaskFitsLimb(task, limb); },
                  base::KeyMap().Add("", task).Add("limb", limb));
  return task;
}

bool WithinLimits(const LimbConfig& limb, const JointVector& q) {
  for (int i = 0; i < kNumJoints; ++i) {
    if (q[i] < limb.joint_lower_deg[i] * kDegToRad || q[i] > limb.joint_upper_deg[i] * kDegToRad) {
      return false;
    }
  }
  return true;
}

}  // namespace

const char* ToString(FailCause cause) {
  static constexpr std::array<const char*, kNumFailCauses> kNames{"none", "interference", "too_far",
                                                                  "ramp", "timeout"};
  return kNames[static_cast<std::size_t>(cause)];
}

std::array<double, 3> TorqueDifferencePairs(const JointVector& tau) {
  const Eigen::Vector3d a = tau.cwiseAbs();
  return {std::abs(a[0] - a[1]), std::abs(a[1] - a[2]), std::abs(a[0] - a[2])};
}

double TorqueDifference(const JointVector& tau) {
  const auto p = TorqueDifferencePairs(tau);
  return (p[0] + p[1] + p[2]) / 3.0;
}

std::optional<JointVector> SolveHomePosture(const LimbConfig& limb, const Eigen::Vector2d& p,
                                            const JointVector& q_hint) {
  JointVector q = q_hint;
  for (int it = 0; it < kHomeIterations; ++it) {
    const Eigen::Vector2d e = p - ForwardKinematics(limb, q)[kNumJoints];
    const EndpointJacobianMatrix J = EndpointJacobian(limb, q);
    const Eigen::Matrix2d JJt = J * J.transpose();
    if (std::abs(JJt.determinant()) < kSingularDet_m4) return std::nullopt;
    const Eigen::Matrix<double, kNumJoints, 2> J_pinv = J.transpose() * JJt.inverse();
    const Eigen::Matrix3d N = Eigen::Matrix3d::Identity() - J_pinv * J;
    JointVector dq = J_pinv * e + kHomeNullGain * N * (q_hint - q);
    const double n = dq.norm();
    if (n > kHomeMaxStep_rad) dq *= kHomeMaxStep_rad / n;
    q += dq;
    if (e.norm() < kHomeConverged_m && n < kHomeConverged_m) break;
  }
  const double err = (p - ForwardKinematics(limb, q)[kNumJoints]).norm();
  if (!(err < kHomeTolerance_m) || !WithinLimits(limb, q)) return std::nullopt;
  return q;
}

TrackingEnv::TrackingEnv(Limb& limb, const LimbConfig& limb_config, const TerrainConfig& terrain,
                         const TaskConfig& task, std::uint64_t seed)
    : limb_(limb),
      limb_config_(limb_config),
      terrain_(terrain),
      task_(Checked(task, limb_config, terrain)),
      gait_(task_.gait),
      rng_(seed) {
  const int levels = static_cast<int>(task_.actions.levels_rad_s.size());
  num_actions_ = levels * levels * levels;
  q_home_ = HomeFor(gait_);
  plan_ = gait_.points();
  path_ = GaitPath::FromPoints(plan_);
  commands_.assign(task_.state.previous_actions, JointVector::Zero());
}

JointVector TrackingEnv::HomeFor(const Gait& gait) const {
  JointVector hint;
  for (int i = 0; i < kNumJoints; ++i) hint[i] = task_.home_hint_deg[i] * kDegToRad;
  const Eigen::Vector2d p0 = gait.points().front().p_W_m;
  const std::optional<JointVector> home = SolveHomePosture(limb_config_, p0, hint);
  if (!home) {
    std::ostringstream msg;
    msg << "gait: point 0 (" << p0.x() << ", " << p0.y() << ") m cannot be reached inside the"
        << " joint limits from task.home_hint_deg (" << task_.home_hint_deg[0] << ", "
        << task_.home_hint_deg[1] << ", " << task_.home_hint_deg[2] << ")";
    throw std::invalid_argument(msg.str());
  }
  return *home;
}

void TrackingEnv::SetGait(const GaitConfig& gait) {
  TaskConfig task = task_;
  task.gait = gait;
  task = Checked(task, limb_config_, terrain_);
  Gait next(task.gait);
  q_home_ = HomeFor(next);
  gait_ = std::move(next);
  task_ = std::move(task);
}

void TrackingEnv::SetTorqueBalanceScale(double scale) {
  GAITLAB_DEMAND(scale >= 0);
  torque_balance_scale_ = scale;
}

JointVector TrackingEnv::DecodeAction(int action) const {
  GAITLAB_DEMAND(action >= 0 && action < num_actions_);
  const auto& lv = task_.actions.levels_rad_s;
  const int n = static_cast<int>(lv.size());
  return JointVector(lv[action / (n * n)], lv[(action / n) % n], lv[action % n]);
}

std::vector<GaitPoint> TrackingEnv::FullPlan() const {
  std::vector<GaitPoint> plan = gait_.points();
  if (ramp_) {
    ReplanOverRamp(gait_.points(), 0, *ramp_, task_.gait.stance_clearance_m,
                   task_.ramp.swing_margin_m, plan);
  }
  return plan;
}

JointVector TrackingEnv::DrawHomePosture() {
  if (task_.home_spread_deg <= 0) return q_home_;
  // Another posture with the endpoint on point 0: the hint moved within the spread, solved again.
  std::uniform_real_distribution<double> offset(-task_.home_spread_deg, task_.home_spread_deg);
  JointVector hint;
  for (int i = 0; i < kNumJoints; ++i)
    hint[i] = (task_.home_hint_deg[i] + offset(rng_)) * kDegToRad;
  const std::optional<JointVector> home =
      SolveHomePosture(limb_config_, gait_.points().front().p_W_m, hint);
  return home ? *home : q_home_;
}

Eigen::VectorXd TrackingEnv::Reset() {
  ramp_.reset();
  ramp_leaving_ = false;
  limb_.PlaceRamp(std::nullopt);
  plan_ = gait_.points();
  path_ = GaitPath::FromPoints(plan_);
  cycle_ = 0;
  cycle_offset_m_ = 0.0;
  limb_.Reset(DrawHomePosture());
  std::fill(commands_.begin(), commands_.end(), JointVector::Zero());
  last_torque_diff_nm_ = TorqueDifference(limb_.state().tau_nm);
  StartCycle();
  return State();
}

void TrackingEnv::StartCycle() {
  target_ = 1;
  step_in_cycle_ = 0;
  steps_on_point_ = 0;
  completed_ = false;
  done_ = false;
  ramp_point_ = -1;
  if (task_.ramp.enabled && (!ramp_ || ramp_leaving_)) {
    std::bernoulli_distribution appears(task_.ramp.appear_probability);
    if (appears(rng_)) {
      std::uniform_int_distribution<int> point(1, gait_.points_per_cycle());
      ramp_point_ = point(rng_);
    }
  }
  MaybePlaceRamp();
}

void TrackingEnv::MaybeRemovePassedRamp() {
  if (!ramp_leaving_) return;
  const std::vector<GaitPoint>& nominal = gait_.points();
  for (const int i : {target_ - 1, target_}) {
    if (plan_[i].p_W_m != nominal[i].p_W_m) return;
  }
  ramp_.reset();
  ramp_leaving_ = false;
  limb_.PlaceRamp(std::nullopt);
  std::copy(nominal.begin() + target_, nominal.end(), plan_.begin() + target_);
  path_ = GaitPath::FromPoints(plan_);
}

bool TrackingEnv::MaybePlaceRamp() {
  MaybeRemovePassedRamp();
  if (ramp_point_ != target_) return false;
  if (ramp_) {
    // The last cycle's ramp is still under the foot: this cycle's appears at a later target.
    ++ramp_point_;
    if (ramp_point_ > gait_.points_per_cycle()) ramp_point_ = -1;
    return false;
  }
  const double lo = gait_.x_min_m() + task_.ramp.x_margin_m;
  const double hi = gait_.x_max_m() - task_.ramp.x_margin_m;
  std::uniform_real_distribution<double> center(lo, hi);
  const LimbState& s = limb_.state();
  for (int draw = 0; draw < kMaxRampDraws; ++draw) {
    const RampGeometry r =
        RampGeometry::FromTerrain(terrain_, center(rng_) - 0.5 * terrain_.ramp_base_m);
    // The ramp must not appear through the limb: every link keeps the stance clearance from it.
    bool clear = true;
    for (int link = 0; link < kNumJoints && clear; ++link) {
      for (int k = 0; k <= kLinkSamples && clear; ++k) {
        const double t = static_cast<double>(k) / kLinkSamples;
        const Eigen::Vector2d p = (1 - t) * s.p_W_m[link] + t * s.p_W_m[link + 1];
        const double d = r.DistanceToRamp(p);
        clear = d > 0.0 && d >= task_.gait.stance_clearance_m;
      }
    }
    if (!clear) continue;
    ramp_ = r;
    ramp_point_ = -1;
    limb_.PlaceRamp(r.placement());
    ReplanOverRamp(gait_.points(), target_, r, task_.gait.stance_clearance_m,
                   task_.ramp.swing_margin_m, plan_);
    path_ = GaitPath::FromPoints(plan_);
    return true;
  }
  // No clear place now: try again at the next target (none after the last one this cycle).
  ++ramp_point_;
  if (ramp_point_ > gait_.points_per_cycle()) ramp_point_ = -1;
  return false;
}

Eigen::VectorXd TrackingEnv::ContinueNextCycle() {
  GAITLAB_DEMAND(completed_ && "ContinueNextCycle after a step that completed a cycle");
  cycle_offset_m_ += plan_.back().ground_offset_m;
  ++cycle_;
  plan_ = FullPlan();
  path_ = GaitPath::FromPoints(plan_);
  ramp_leaving_ = task_.ramp.per_cycle && ramp_.has_value();
  StartCycle();
  return State();
}

double TrackingEnv::GroundOffsetAt(const Eigen::Vector2d& p) const {
  // Interpolate between the previous point and the target along their segment, so the offset
  // follows the stance foot smoothly (it stays still in G) rather than jumping at each point.
  const GaitPoint& a = plan_[target_ - 1];
  const GaitPoint& b = plan_[target_];
  const Eigen::Vector2d ab = b.p_W_m - a.p_W_m;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a.p_W_m).dot(ab) / len2, 0.0, 1.0) : 1.0;
  return cycle_offset_m_ + a.ground_offset_m + t * (b.ground_offset_m - a.ground_offset_m);
}

Eigen::VectorXd TrackingEnv::State() const {
  // After a completed cycle the next target is point 1 of the next cycle.
  return completed_ ? StateFor(FullPlan()[1].p_W_m) : StateFor(plan_[target_].p_W_m);
}

Eigen::VectorXd TrackingEnv::StateFor(const Eigen::Vector2d& target) const {
  // The policy sees what the sensors report.
  const StateConfig& c = task_.state;
  const Measurement& s = limb_.state().measured;
  const Eigen::Vector2d v = target - s.endpoint_W_m;
  Eigen::VectorXd x(c.size());
  int k = 0;
  const double angle = std::atan2(v.y(), v.x());
  if (c.angle_encoding == "cos_sin") {
    const double n = v.norm();
    // A target exactly at the endpoint has no direction; (0, 0) says so without a jump.
    x[k++] = n > 0 ? v.x() / n : 0.0;
    x[k++] = n > 0 ? v.y() / n : 0.0;
  } else {
    x[k++] = angle / kPi;
  }
  x[k++] = v.norm() / c.distance_scale_m;
  for (int i = 0; i < kNumJoints; ++i) x[k++] = s.q_rad[i] / kPi;
  if (c.include_velocities) {
    for (int i = 0; i < kNumJoints; ++i) x[k++] = s.omega_rad_s[i] / c.velocity_scale_rad_s;
  }
  if (c.include_previous_action) {
    const int n = static_cast<int>(commands_.size());
    for (int age = 0; age < n; ++age) {
      const JointVector& cmd = commands_[(newest_ - age + n) % n];
      for (int i = 0; i < kNumJoints; ++i) x[k++] = cmd[i] / c.velocity_scale_rad_s;
    }
  }
  GAITLAB_DEMAND(k == c.size());
  return x;
}

StepResult TrackingEnv::Step(int action) {
  GAITLAB_DEMAND(action >= 0 && action < num_actions_);
  return Advance(DecodeAction(action));
}

StepResult TrackingEnv::StepCommand(const JointVector& omega_cmd) {
  const double limit = limb_config_.velocity_limit_rad_s;
  return Advance(omega_cmd.cwiseMax(-limit).cwiseMin(limit));
}

StepResult TrackingEnv::StepReference(const JointReference& reference) {
  const double limit = limb_config_.velocity_limit_rad_s;
  JointReference bounded = reference;
  bounded.omega_rad_s = reference.omega_rad_s.cwiseMax(-limit).cwiseMin(limit);
  return Advance(bounded.omega_rad_s, &bounded);
}

StepResult TrackingEnv::Advance(const JointVector& cmd, const JointReference* reference) {
  GAITLAB_DEMAND(!done_ && "Step after the attempt ended: call Reset or ContinueNextCycle");
  const RewardConfig& w = task_.reward;
  const int n_points = gait_.points_per_cycle();
  const GaitPoint target = plan_[target_];
  const double d_before = (target.p_W_m - limb_.state().measured.endpoint_W_m).norm();

  // Act
  if (reference != nullptr) {
    limb_.CommandReference(*reference);
  } else {
    limb_.Command(cmd);
  }
  limb_.Advance();
  // The task is judged and rewarded on what the sensors report, as on the real limb; the metrics
  // (path_err_m, endpoint_W_m) record the truth.
  const LimbState& s = limb_.state();
  const Eigen::Vector2d p = s.endpoint_W_m();
  const Eigen::Vector2d measured = s.measured.endpoint_W_m;
  const double d_after = (target.p_W_m - measured).norm();
  const double path_err = path_.Distance(p);
  const double measured_path_err = path_.Distance(measured);
  const double torque_diff = TorqueDifference(s.tau_nm);
  ++steps_on_point_;

  // Judge: a failure outranks a reach in the same step.
  FailCause cause = FailCause::kNone;
  const bool finite = p.allFinite() && s.q_rad.allFinite() && measured.allFinite();
  if (s.contacts.ramp[kNumJoints - 1]) {
    cause = FailCause::kRamp;
  } else if (s.interference != Interference::kNone || !finite) {
    cause = FailCause::kInterference;
  } else if (measured_path_err > task_.fail_distance_m) {
    cause = FailCause::kTooFar;
  }
  const bool reached = cause == FailCause::kNone && d_after <= task_.reach_threshold_m;
  if (cause == FailCause::kNone && !reached && steps_on_point_ >= task_.max_steps_per_point) {
    cause = FailCause::kTimeout;
  }

  // Reward
  StepResult r;
  StepInfo& info = r.info;
  RewardTerms& t = info.terms;
  if (reached) t.reach = w.reach;
  if (w.progress_mode == "binary") {
    t.progress = d_after < d_before ? w.progress : 0.0;
  } else {
    t.progress = w.progress * (d_before - d_after) / w.progress_scale_m;
  }
  t.step = w.step;
  if (cause != FailCause::kNone) t.fail = w.fail;
  const double w_torque = w.torque_balance * torque_balance_scale_;
  if (w.torque_mode == "delta") {
    t.torque_balance = torque_diff < last_torque_diff_nm_ ? w_torque : 0.0;
  } else if (w.torque_mode == "relative") {
    // The difference per the torque the motors carry: the same weight at 3 kg and at 7 kg.
    const double carried_nm = s.tau_nm.cwiseAbs().mean();
    t.torque_balance = -w_torque * torque_diff / (carried_nm + w.torque_scale_nm);
  } else {
    t.torque_balance = -w_torque * torque_diff / w.torque_scale_nm;
  }
  t.path = -w.path * measured_path_err / w.path_scale_m;
  if (w.foot_angle > 0) {
    // The foot link's angle in W, θ3 = q1 + q2 + q3, against the home posture's: the one freedom
    // the redundant limb has at a given endpoint, along which it otherwise drifts.
    const double drift = (s.measured.q_rad.sum() - q_home_.sum()) / w.foot_angle_scale_rad;
    t.foot_angle = -w.foot_angle * drift * drift;
  }
  r.reward = t.total();

  // Record
  info.reached = reached;
  info.fail_cause = cause;
  info.interference = s.interference;
  info.cycle = cycle_;
  info.step = step_in_cycle_;
  info.point = target_;
  info.phase = target.phase;
  info.target_W_m = target.p_W_m;
  info.endpoint_W_m = p;
  info.distance_m = d_after;
  info.path_err_m = path_err;
  info.ground_offset_m = GroundOffsetAt(p);
  info.omega_cmd_rad_s = cmd;
  info.tau_nm = s.tau_nm;
  info.torque_diff_nm = torque_diff;
  info.torque_diff_pairs_nm = TorqueDifferencePairs(s.tau_nm);
  info.contacts = s.contacts;
  last_torque_diff_nm_ = torque_diff;
  newest_ = (newest_ + 1) % static_cast<int>(commands_.size());
  commands_[newest_] = cmd;
  ++step_in_cycle_;

  // Advance the target, end the attempt
  if (cause != FailCause::kNone) {
    done_ = true;
    r.truncated = cause == FailCause::kTimeout;
    r.terminal = !r.truncated;
    ++fail_counts_[static_cast<int>(cause)];
  } else if (reached) {
    steps_on_point_ = 0;
    if (target_ == n_points) {
      completed_ = true;
      done_ = true;
      info.cycle_completed = true;
      r.terminal = task_.completion_is_terminal;
      r.truncated = !r.terminal;
      ++fail_counts_[static_cast<int>(FailCause::kNone)];
    } else {
      ++target_;
      info.ramp_appeared = MaybePlaceRamp();
    }
  }
  r.state = State();
  return r;
}

std::string TrackingEnv::generator_state() const {
  std::ostringstream text;
  text << rng_;
  return text.str();
}

void TrackingEnv::SetGeneratorState(const std::string& state) {
  std::istringstream text(state);
  std::mt19937_64 restored;
  text >> restored;
  if (!text) throw std::invalid_argument("TrackingEnv: unreadable generator state");
  rng_ = restored;
}

}  // namespace sim2d
