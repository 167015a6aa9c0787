#include "sim2d/task_config.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sim2d {
namespace {

constexpr double kMaxStride_m = 1.0;
constexpr double kMaxStepHeight_m = 0.5;
constexpr double kMaxStanceClearance_m = 0.1;
constexpr double kMaxCenterAbs_m = 1.0;
constexpr int kMinPointsPerCycle = 4;
constexpr int kMaxPointsPerCycle = 2000;
constexpr double kMaxRampMargin_m = 0.5;
constexpr double kMaxWeight = 1e6;
constexpr double kMaxScale_m = 1.0;
constexpr double kMaxTorqueScale_nm = 1e3;
constexpr int kMaxLevels = 9;
constexpr double kMaxSpeed_rad_s = 100.0;
constexpr double kMaxGain_per_s = 1e3;
constexpr double kMaxDamping_m = 1.0;
constexpr double kMaxPathSpeed_m_s = 10.0;
constexpr double kMaxNullSpaceGain = 100.0;
constexpr double kMaxBarrierWeight = 1e8;
constexpr double kMaxReach_m = 0.1;
constexpr double kMaxFailDistance_m = 1.0;
constexpr int kMaxStepsPerPoint = 1'000'000;
constexpr double kMaxHintAbs_deg = 180.0;

template <typename T>
void Require(bool ok, const std::string& field, const T& value, const std::string& allowed) {
  if (ok) return;
  std::ostringstream msg;
  msg << field << " = " << value << " is out of range: expected " << allowed;
  throw std::invalid_argument(msg.str());
}

void RequireChoice(const std::string& field, const std::string& value,
                   std::initializer_list<const char*> choices) {
  for (const char* c : choices) {
    if (value == c) return;
  }
  std::ostringstream msg;
  msg << field << " = '" << value << "' is not allowed: expected ";
  bool first = true;
  for (const char* c : choices) {
    msg << (first ? "" : " | ") << c;
    first = false;
  }
  throw std::invalid_argument(msg.str());
}

}  // namespace

void GaitConfig::Validate() const {
  RequireChoice("gait.type", type, {"cycloid", "ellipse", "points"});
  Require(stride_m > 0 && stride_m <= kMaxStride_m, "gait.stride_m", stride_m, "(0, 1] m");
  Require(step_height_m > 0 && step_height_m <= kMaxStepHeight_m, "gait.step_height_m",
          step_height_m, "(0, 0.5] m");
  Require(stance_clearance_m >= 0 && stance_clearance_m <= kMaxStanceClearance_m,
          "gait.stance_clearance_m", stance_clearance_m, "[0, 0.1] m");
  Require(std::abs(center_x_m) <= kMaxCenterAbs_m, "gait.center_x_m", center_x_m, "[-1, 1] m");
  Require(points_per_cycle >= kMinPointsPerCycle && points_per_cycle <= kMaxPointsPerCycle,
          "gait.points_per_cycle", points_per_cycle, "[4, 2000]");
  Require(swing_fraction > 0 && swing_fraction < 1, "gait.swing_fraction", swing_fraction,
          "(0, 1)");
  RequireChoice("gait.spacing", spacing, {"arc_length", "phase"});
  if (type == "points" && points_file.empty()) {
    throw std::invalid_argument("gait.points_file is empty: type 'points' needs a CSV file");
  }
}

void RampConfig::Validate() const {
  Require(appear_probability >= 0 && appear_probability <= 1, "ramp.appear_probability",
          appear_probability, "[0, 1]");
  Require(x_margin_m >= 0 && x_margin_m <= kMaxRampMargin_m, "ramp.x_margin_m", x_margin_m,
          "[0, 0.5] m");
  Require(swing_margin_m >= 0 && swing_margin_m <= kMaxRampMargin_m, "ramp.swing_margin_m",
          swing_margin_m, "[0, 0.5] m");
}

void RewardConfig::Validate() const {
  Require(reach >= 0 && reach <= kMaxWeight, "reward.reach", reach, "[0, 1e6]");
  Require(progress >= 0 && progress <= kMaxWeight, "reward.progress", progress, "[0, 1e6]");
  RequireChoice("reward.progress_mode", progress_mode, {"binary", "proportional"});
  Require(progress_scale_m > 0 && progress_scale_m <= kMaxScale_m, "reward.progress_scale_m",
          progress_scale_m, "(0, 1] m");
  Require(step <= 0 && step >= -kMaxWeight, "reward.step", step, "[-1e6, 0]");
  Require(fail <= 0 && fail >= -kMaxWeight, "reward.fail", fail, "[-1e6, 0]");
  Require(torque_balance >= 0 && torque_balance <= kMaxWeight, "reward.torque_balance",
          torque_balance, "[0, 1e6]");
  RequireChoice("reward.torque_mode", torque_mode, {"delta", "penalty"});
  Require(torque_scale_nm > 0 && torque_scale_nm <= kMaxTorqueScale_nm, "reward.torque_scale_nm",
          torque_scale_nm, "(0, 1000] N·m");
  Require(path >= 0 && path <= kMaxWeight, "reward.path", path, "[0, 1e6]");
  Require(path_scale_m > 0 && path_scale_m <= kMaxScale_m, "reward.path_scale_m", path_scale_m,
          "(0, 1] m");
}

void ActionConfig::Validate() const {
  const int n = static_cast<int>(levels_rad_s.size());
  Require(n >= 1 && n <= kMaxLevels, "actions.levels_rad_s (count)", n, "1 to 9 levels");
  for (int i = 0; i < n; ++i) {
    const double v = levels_rad_s[i];
    Require(std::isfinite(v) && std::abs(v) <= kMaxSpeed_rad_s,
            "actions.levels_rad_s[" + std::to_string(i) + "]", v, "[-100, 100] rad/s");
    for (int j = 0; j < i; ++j) {
      Require(levels_rad_s[j] != v, "actions.levels_rad_s[" + std::to_string(i) + "]", v,
              "a value not already in the list");
    }
  }
}

int StateConfig::size() const {
  constexpr int kBase = 5;  // direction, distance, q1..q3
  constexpr int kBlock = 3;
  return kBase + (angle_encoding == "cos_sin" ? 1 : 0) + (include_velocities ? kBlock : 0) +
         (include_previous_action ? kBlock : 0);
}

void StateConfig::Validate() const {
  RequireChoice("state.angle_encoding", angle_encoding, {"angle", "cos_sin"});
  Require(distance_scale_m > 0 && distance_scale_m <= kMaxScale_m, "state.distance_scale_m",
          distance_scale_m, "(0, 1] m");
  Require(velocity_scale_rad_s > 0 && velocity_scale_rad_s <= kMaxSpeed_rad_s,
          "state.velocity_scale_rad_s", velocity_scale_rad_s, "(0, 100] rad/s");
}

void IkConfig::Validate() const {
  Require(kp_per_s >= 0 && kp_per_s <= kMaxGain_per_s, "ik.kp_per_s", kp_per_s, "[0, 1000] 1/s");
  Require(damping_m >= 0 && damping_m <= kMaxDamping_m, "ik.damping_m", damping_m, "[0, 1] m");
  Require(max_speed_rad_s > 0 && max_speed_rad_s <= kMaxSpeed_rad_s, "ik.max_speed_rad_s",
          max_speed_rad_s, "(0, 100] rad/s");
  RequireChoice("ik.mode", mode, {"points", "track"});
  Require(path_speed_m_s > 0 && path_speed_m_s <= kMaxPathSpeed_m_s, "ik.path_speed_m_s",
          path_speed_m_s, "(0, 10] m/s");
  Require(max_lead_m > 0 && max_lead_m <= kMaxScale_m, "ik.max_lead_m", max_lead_m, "(0, 1] m");
  Require(null_space_gain >= 0 && null_space_gain <= kMaxNullSpaceGain, "ik.null_space_gain",
          null_space_gain, "[0, 100]");
  Require(posture_weight_nm_per_rad2 >= 0 && posture_weight_nm_per_rad2 <= kMaxGain_per_s,
          "ik.posture_weight_nm_per_rad2", posture_weight_nm_per_rad2, "[0, 1000] N·m/rad²");
  Require(min_joint_height_m >= 0 && min_joint_height_m <= kMaxScale_m, "ik.min_joint_height_m",
          min_joint_height_m, "[0, 1] m");
  Require(barrier_weight_nm_per_m2 >= 0 && barrier_weight_nm_per_m2 <= kMaxBarrierWeight,
          "ik.barrier_weight_nm_per_m2", barrier_weight_nm_per_m2, "[0, 1e8] N·m/m²");
}

void TaskConfig::Validate() const {
  gait.Validate();
  ramp.Validate();
  reward.Validate();
  actions.Validate();
  state.Validate();
  Require(2 * ramp.x_margin_m < gait.stride_m, "ramp.x_margin_m", ramp.x_margin_m,
          "less than half of gait.stride_m");
  Require(reach_threshold_m > 0 && reach_threshold_m <= kMaxReach_m, "task.reach_threshold_m",
          reach_threshold_m, "(0, 0.1] m");
  Require(fail_distance_m > 0 && fail_distance_m <= kMaxFailDistance_m, "task.fail_distance_m",
          fail_distance_m, "(0, 1] m");
  Require(max_steps_per_point >= 1 && max_steps_per_point <= kMaxStepsPerPoint,
          "task.max_steps_per_point", max_steps_per_point, "[1, 1e6]");
  for (int i = 0; i < 3; ++i) {
    Require(std::abs(home_hint_deg[i]) <= kMaxHintAbs_deg,
            "task.home_hint_deg[" + std::to_string(i) + "]", home_hint_deg[i], "[-180, 180] deg");
  }
}

}  // namespace sim2d
