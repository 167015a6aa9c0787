#include "sim2d/task_config.h"

namespace sim2d {

void GaitConfig::Validate() const {
  base::Require(type != "points" || !points_file.empty(), points_file,
                "a CSV file when {} is 'points'", type);
}

void ActionConfig::Validate() const {
  for (std::size_t i = 0; i < levels_rad_s.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      base::Require(levels_rad_s[j] != levels_rad_s[i], levels_rad_s[i],
                    "a value not already in the list");
    }
  }
}

int StateConfig::size() const {
  constexpr int kBase = 5;  // direction, distance, q1..q3
  constexpr int kBlock = 3;
  return kBase + (angle_encoding == "cos_sin" ? 1 : 0) + (include_velocities ? kBlock : 0) +
         (include_previous_action ? kBlock * previous_actions : 0);
}

void TaskConfig::Validate() const {
  base::Require(2 * ramp.x_margin_m < gait.stride_m, ramp.x_margin_m, "less than half of {}",
                gait.stride_m);
}

void CheckTaskFitsLimb(const TaskConfig& task, const LimbConfig& limb) {
  for (const double& v : task.actions.levels_rad_s) {
    base::Require(v >= -limb.velocity_limit_rad_s && v <= limb.velocity_limit_rad_s, v,
                  "within ±{}", limb.velocity_limit_rad_s);
  }
  for (int i = 0; i < 3; ++i) {
    const double& hint = task.home_hint_deg[i];
    base::Require(hint >= limb.joint_lower_deg[i] && hint <= limb.joint_upper_deg[i], hint,
                  "within the joint limits [{}, {}]", limb.joint_lower_deg[i],
                  limb.joint_upper_deg[i]);
  }
}

}  // namespace sim2d
