#pragma once
/// The tracking task's configuration (DESIGN §3): the experiment file's `gait`, `ramp`, `reward`,
/// `actions`, `state` and `task` sections, one struct each, key = field name. Every field has an
/// in-class default and a `///` line giving its unit and range; `Validate()` throws
/// std::invalid_argument naming the key (`section.key`) and the allowed range.

#include <array>
#include <string>
#include <vector>

namespace sim2d {

/// The gait the endpoint follows, in W (DESIGN §3). Points are numbered 0..N within a cycle: point
/// 0 is the lift-off point at the rear end of the stride (where an attempt starts),
/// points 1..n_swing the swing (the last one the touch-down point at the front end), then the
/// stance back to the rear end; point N is point 0 of the next cycle, which closes the cycle. A
/// point's phase is that of the motion that leads to it, so the touch-down point is `swing` and
/// point 0 is `stance`.
struct GaitConfig {
  /// `cycloid` (DESIGN §3), `ellipse` (a half-ellipse swing over the same stance line) or `points`
  /// (the points of `points_file`, used as given).
  std::string type = "cycloid";
  /// Stride length S along x, m. Range (0, 1].
  double stride_m = 0.16;
  /// Step height h of the swing above the stance line, m. Range (0, 0.5].
  double step_height_m = 0.04;
  /// Height y_s of the stance line above the ground (and, over a ramp, the least distance from a
  /// stance point to the ramp's surface), m. Range [0, 0.1].
  double stance_clearance_m = 0.010;
  /// x of the stride's centre in W (0 = under the hip), m. Range [-1, 1].
  double center_x_m = 0.0;
  /// Target points per cycle N (cycloid, ellipse; a points file sets its own). Range [4, 2000].
  int points_per_cycle = 40;
  /// Share of the N points that lie on the swing, rounded, at least 2 swing and 2 stance points.
  /// 0.5 gives 20 + 20: the default cycloid's swing is 1.19 times as long as its stance, so the
  /// spacing is 9.5 mm on the swing and 8 mm on the stance. Range (0, 1).
  double swing_fraction = 0.5;
  /// How swing points are spread along the curve: `arc_length` (equal distances, so no point is
  /// reached for free) or `phase` (equal steps of φ, the cycloid's own timing: the first points
  /// are 1 mm apart). The stance points are always equally spaced.
  std::string spacing = "arc_length";
  /// For type `points`: a CSV file of `x,y` (m, W) or `x,y,phase` (`swing`/`stance`) lines, one
  /// point per line, in order, points 0..N−1 (the cycle closes back to the first). Blank lines, `#`
  /// comments and one header line are skipped. Without a phase column a point is `stance` when it
  /// lies behind (smaller x than) the point before it, the stance foot moving back under the hip.
  /// At least 4 points. Relative paths are taken as given (from the working directory).
  std::string points_file;

  /// @throws std::invalid_argument naming the field and its allowed range.
  void Validate() const;
};

/// The ramp obstacle (DESIGN §3); its shape is the TerrainConfig's trapezoid.
///
/// At every Reset and every ContinueNextCycle, while no ramp is in place, the env draws whether the
/// ramp appears in this cycle (`appear_probability`) and, if so, at which target point (uniform
/// over the cycle's targets 1..N): when that point becomes the target the ramp is placed at a
/// random x and the points still to come are re-planned. Its centre is drawn uniformly over [stride
/// start + x_margin_m, stride end − x_margin_m]; a draw that would put the ramp within the stance
/// clearance of any link (it would appear under the foot) is drawn again, and after 32 failed
/// draws the appearance moves to the next target. The ramp stays until Reset.
struct RampConfig {
  /// Whether a ramp can appear at all.
  bool enabled = false;
  /// Probability that the ramp appears during a cycle (while none is in place), 1. Range [0, 1].
  double appear_probability = 0.5;
  /// Margin between the stride's ends and the range of the ramp's centre, m. Range [0, 0.5],
  /// less than half the stride.
  double x_margin_m = 0.0;
  /// How far ahead of (and behind) the ramp a swing point is already lifted, m: the swing rises
  /// over the ramp before the toe reaches its slope. Range [0, 0.5].
  double swing_margin_m = 0.02;

  /// @throws std::invalid_argument naming the field and its allowed range.
  void Validate() const;
};

/// The reward's weighted terms (DESIGN §3). Each term is weight × feature; a weight of 0 turns the
/// term off. Signs: reach, progress, torque_balance and path are ≥ 0 (a reward, or for path and the
/// torque penalty a cost through a negative feature); step and fail are ≤ 0 (costs).
struct RewardConfig {
  /// Paid when the target point is reached (feature 1). Range [0, 1e6].
  double reach = 10.0;
  /// Paid when the distance to the target went down this step. Range [0, 1e6].
  double progress = 1.0;
  /// `binary`: feature 1 when the distance went down, else 0; `proportional`: feature
  /// (d_before − d_after) / progress_scale_m, negative when the endpoint moved away.
  std::string progress_mode = "binary";
  /// Distance that counts as one unit of progress in `proportional` mode, m. Range (0, 1].
  double progress_scale_m = 0.001;
  /// Paid every step (feature 1), a cost. Range [-1e6, 0].
  double step = -0.1;
  /// Paid at a failure (feature 1), which ends the attempt. Range [-1e6, 0].
  double fail = -50.0;
  /// Torque balance (DESIGN §4's torque difference D). Range [0, 1e6].
  double torque_balance = 0.0;
  /// `delta` (the paper's form): feature 1 when D went down this step, else 0; `penalty`: feature
  /// −D / torque_scale_nm every step (measured better, DESIGN §3).
  std::string torque_mode = "penalty";
  /// Torque difference that counts as one unit in `penalty` mode, N·m. Range (0, 1e3].
  double torque_scale_nm = 1.0;
  /// Per-step cost on the endpoint's distance e to the gait path: feature −e / path_scale_m.
  /// Off in the paper's configurations. Range [0, 1e6].
  double path = 0.0;
  /// Path distance that counts as one unit, m. Range (0, 1].
  double path_scale_m = 0.001;

  /// @throws std::invalid_argument naming the field and its allowed range.
  void Validate() const;
};

/// The discrete action set: every combination of one velocity level per joint (L levels → L³
/// actions). Action a decodes to levels (a / L², (a / L) mod L, a mod L) for joints (1, 2, 3).
struct ActionConfig {
  /// Joint speed levels, rad/s: 1 to 9 distinct values, each within the limb's velocity limit
  /// (checked by TrackingEnv). The default {−0.5, 0, +0.5} gives 27 actions and is what learned
  /// (DESIGN §3).
  std::vector<double> levels_rad_s{-0.5, 0.0, 0.5};

  /// @throws std::invalid_argument naming the field and its allowed range.
  void Validate() const;
};

/// What the policy sees. The paper's 5 values are (angle of the vector endpoint→target in W, its
/// length, q1, q2, q3) scaled to about unit range: angle / π, length / distance_scale_m, q / π.
/// The 5-value state is not Markov: the limb keeps moving for a step after the command changes
/// (the joint speeds are hidden state), so two optional blocks may be appended.
struct StateConfig {
  /// Append ω1..ω3 / velocity_scale_rad_s (3 values).
  bool include_velocities = false;
  /// Append the previous step's joint speed command / velocity_scale_rad_s (3 values; zero after
  /// Reset). On a stiff limb this carries the same information as the velocities.
  bool include_previous_action = false;
  /// `angle`: the direction as angle / π in (−1, 1] (the paper's; it jumps from +1 to −1 when the
  /// target passes behind the endpoint); `cos_sin`: the direction as (cos, sin), two values that
  /// do not jump.
  std::string angle_encoding = "angle";
  /// Distance to the target that scales to 1, m. Range (0, 1].
  double distance_scale_m = 0.02;
  /// Joint speed that scales to 1, rad/s. Range (0, 100].
  double velocity_scale_rad_s = 0.5;

  /// The state vector's length for these options.
  int size() const;
  /// @throws std::invalid_argument naming the field and its allowed range.
  void Validate() const;
};

/// The resolved-rate inverse-kinematics baseline (issue 7, sim2d/ik_controller.h): q̇ =
/// J⁺(kp·(p_target − p) + v_ff) by damped least squares, clamped to the velocity limit, with
/// optional null-space torque balancing. The experiment file's `ik` section.
struct IkConfig {
  /// Position gain, 1/s. Range [0, 1e3].
  double kp_per_s = 20.0;
  /// Damping λ of the damped least-squares inverse (J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹), m. Range [0, 1].
  double damping_m = 0.01;
  /// Largest joint speed the controller commands, rad/s (further limited by the limb's limit).
  /// Range (0, 100].
  double max_speed_rad_s = 0.5;
  /// `points`: the target steps through the gait points as the env advances them; `track`: a
  /// reference moves along the gait path at path_speed_m_s with velocity feed-forward.
  std::string mode = "points";
  /// Reference speed along the gait path in `track` mode, m/s. Range (0, 10].
  double path_speed_m_s = 0.05;
  /// How far ahead of the endpoint's closest path point the `track` reference may run, m; the
  /// reference waits when the limb falls behind. Range (0, 1].
  double max_lead_m = 0.01;
  /// Null-space torque balancing gain α (0 = off): q̇ += α(I − J⁺J)(−∇c), c the static torque
  /// difference (TorqueDifference of the analytic static torques), rad/s per N·m/rad of gradient.
  /// Range [0, 100].
  double null_space_gain = 0.0;
  /// Weight w of a posture term added to the null-space cost, c(q) + w·|q − q_home|², N·m/rad².
  /// Without it the balancing keeps folding the ankle back until the shank touches the ground
  /// (measured at 3 kg: interference in the third cycle at α = 0.2). Range [0, 1e3].
  double posture_weight_nm_per_rad2 = 0.3;
  /// The knee and the ankle should stay this high above the ground, m: below it a barrier
  /// barrier_weight·(min_joint_height_m − y)² joins the null-space cost. The balancing folds the
  /// ankle back, which brings the shank down to the ground (measured at 7 kg: interference in the
  /// second cycle without it). Range [0, 1].
  double min_joint_height_m = 0.04;
  /// Weight of that barrier, N·m/m². Range [0, 1e8].
  double barrier_weight_nm_per_m2 = 1e4;
  /// Quantise each joint's command to the nearest of actions.levels_rad_s (a DQN-like controller).
  bool quantize = false;

  /// @throws std::invalid_argument naming the field and its allowed range.
  void Validate() const;
};

/// The whole task: the sections above plus the attempt's rules (`task` section).
struct TaskConfig {
  GaitConfig gait;
  RampConfig ramp;
  RewardConfig reward;
  ActionConfig actions;
  StateConfig state;

  /// A point counts as reached when the endpoint is within this distance, m. Range (0, 0.1].
  double reach_threshold_m = 0.005;
  /// The attempt fails (`too_far`) when the endpoint is further than this from the gait path, m.
  /// Range (0, 1].
  double fail_distance_m = 0.03;
  /// The attempt fails (`timeout`) after this many steps on one target point. Range [1, 1e6].
  int max_steps_per_point = 100;
  /// Preferred posture for the home posture's IK solve (the home posture puts the endpoint on the
  /// first gait point and is the closest such posture to this one), degrees: thigh forward, knee
  /// bent backwards like a leg, foot down. Each within the limb's joint limits.
  std::array<double, 3> home_hint_deg{30.0, -60.0, 30.0};
  /// Whether a completed cycle is a terminal state for the learner. false (the default): the gait
  /// goes on, so a completed cycle is a truncation and the learner should bootstrap from the state
  /// returned (which already shows the next cycle's first target).
  bool completion_is_terminal = false;

  /// Validates every section. @throws std::invalid_argument naming the field and its range.
  void Validate() const;
};

}  // namespace sim2d
