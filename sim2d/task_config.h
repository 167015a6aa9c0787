#pragma once
/// The tracking task's configuration (docs/design.md §4): the experiment file's `gait`, `ramp`,
/// `reward`, `actions`, `state` and `task` sections, one struct each. Each field's key, unit, range
/// and doc line are its Describe line (base/fields.h).

#include <array>
#include <string>
#include <vector>

#include "base/fields.h"
#include "sim2d/limb_config.h"

namespace sim2d {

/// The gait the endpoint follows, in W (docs/design.md §4). Points are numbered 0..N within a
/// cycle: point 0 is the lift-off point at the rear end of the stride (where an attempt starts),
/// points 1..n_swing the swing (the last one the touch-down point at the front end), then the
/// stance back to the rear end; point N is point 0 of the next cycle, which closes the cycle. A
/// point's phase is that of the motion that leads to it, so the touch-down point is `swing` and
/// point 0 is `stance`.
struct GaitConfig {
  std::string type{"cycloid"};
  double stride_m{0.16};
  double step_height_m{0.04};
  /// Over a ramp, also the least distance from a stance point to the ramp's surface.
  double stance_clearance_m{0.010};
  double center_x_m{0.0};
  /// Cycloid and ellipse; a points file sets its own.
  int points_per_cycle{40};
  /// Rounded, at least 2 swing and 2 stance points. 0.5 gives 20 + 20: the default cycloid's swing
  /// is 1.19 times as long as its stance, so the spacing is 9.5 mm on the swing and 8 mm on the
  /// stance.
  double swing_fraction{0.5};
  /// `arc_length` gives equal distances (so no point is reached for free); `phase` equal steps of
  /// φ, the cycloid's own timing (the first points are then 1 mm apart). Stance points are always
  /// equally spaced.
  std::string spacing{"arc_length"};
  /// One point per line, in order, points 0..N−1 (the cycle closes back to the first). Blank lines,
  /// `#` comments and one header line are skipped. Without a phase column a point is `stance` when
  /// it lies behind (smaller x than) the point before it, the stance foot moving back under the
  /// hip. At least 4 points. A relative path is taken from the working directory.
  std::string points_file;

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Choice("type", type, {"cycloid", "ellipse", "points"},
             "the gait's shape: cycloid, half-ellipse swing, or the points of gait.points_file");
    v.Field("stride_m", stride_m, "m", Range::LeftOpen(0, 1), "stride length S along x");
    v.Field("step_height_m", step_height_m, "m", Range::LeftOpen(0, 0.5),
            "step height h of the swing above the stance line");
    v.Field("stance_clearance_m", stance_clearance_m, "m", Range::Closed(0, 0.1),
            "height of the stance line above the ground (and above the ramp)");
    v.Field("center_x_m", center_x_m, "m", Range::Closed(-1, 1),
            "x of the stride's centre in W (0 = under the hip)");
    v.Field("points_per_cycle", points_per_cycle, "1", Range::Closed(4, 2000),
            "target points per cycle");
    v.Field("swing_fraction", swing_fraction, "1", Range::Open(0, 1),
            "share of the points on the swing");
    v.Choice("spacing", spacing, {"arc_length", "phase"},
             "swing points at equal distances or at equal steps of the cycloid's phase");
    v.Text("points_file", points_file, "for type points: a CSV of x,y[,phase] lines in W, m");
  }
  /// Type `points` names a file. @throws base::RuleBroken.
  void Validate() const;
};

/// The ramp obstacle (docs/design.md §4); its shape is the TerrainConfig's trapezoid.
///
/// At every Reset and every ContinueNextCycle, while no ramp is in place, the env draws whether the
/// ramp appears in this cycle (`appear_probability`) and, if so, at which target point (uniform
/// over the cycle's targets 1..N): when that point becomes the target the ramp is placed at a
/// random x and the points still to come are re-planned. Its centre is drawn uniformly over [stride
/// start + x_margin_m, stride end − x_margin_m]; a draw that would put the ramp within the stance
/// clearance of any link (it would appear under the foot) is drawn again, and after 32 failed
/// draws the appearance moves to the next target. The ramp stays until Reset.
struct RampConfig {
  bool enabled{false};
  double appear_probability{0.5};
  double x_margin_m{0.0};
  /// The swing rises over the ramp before the toe reaches its slope.
  double swing_margin_m{0.02};
  bool per_cycle{false};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Flag("enabled", enabled, "whether a ramp can appear");
    v.Field("appear_probability", appear_probability, "1", Range::Closed(0, 1),
            "probability that the ramp appears during a cycle (while none is in place)");
    v.Field("x_margin_m", x_margin_m, "m", Range::Closed(0, 0.5),
            "margin between the stride's ends and the range of the ramp's centre");
    v.Field("swing_margin_m", swing_margin_m, "m", Range::Closed(0, 0.5),
            "how far ahead of and behind the ramp the swing is already lifted");
    v.Flag("per_cycle", per_cycle,
           "every chained cycle draws its own ramp (the last one leaves once the foot is clear)");
  }
};

/// The reward's weighted terms (docs/design.md §4). Each term is weight × feature; a weight of 0
/// turns the term off. Signs: reach, progress, torque_balance, path and foot_angle are ≥ 0 (a
/// reward, or for path, foot_angle and the torque penalty a cost through a negative feature); step
/// and fail are ≤ 0 (costs).
struct RewardConfig {
  double reach{10.0};
  double progress{1.0};
  /// `binary`: feature 1 when the distance went down, else 0; `proportional`: feature
  /// (d_before − d_after) / progress_scale_m, negative when the endpoint moved away.
  std::string progress_mode{"binary"};
  double progress_scale_m{0.001};
  double step{-0.1};
  double fail{-50.0};
  /// The torque difference D of docs/design.md §5.
  double torque_balance{0.0};
  /// `delta` (the paper's form): feature 1 when D went down this step, else 0; `penalty`: feature
  /// −D / torque_scale_nm every step (measured better, docs/RESULTS.md); `relative`: −D / (mean of
  /// the motors' |τ| + torque_scale_nm), so the term keeps its weight as the load grows.
  std::string torque_mode{"penalty"};
  double torque_scale_nm{1.0};
  /// Feature −e / path_scale_m, e the endpoint's distance to the gait path.
  double path{0.0};
  double path_scale_m{0.001};
  /// Feature −((θ3 − θ3_home) / foot_angle_scale_rad)², θ3 = q1 + q2 + q3 the foot link's angle in
  /// W and θ3_home the gait's home posture's. Three joints place a planar endpoint with one
  /// freedom left, roughly the foot's angle: without a cost on it the ankle drifts from cycle to
  /// cycle of a chain (issue 23 measured cycles starting with the ankle 1 rad from home failing).
  double foot_angle{0.0};
  double foot_angle_scale_rad{0.5};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("reach", reach, "1", Range::Closed(0, 1e6), "paid when the target point is reached");
    v.Field("progress", progress, "1", Range::Closed(0, 1e6),
            "paid when the distance to the target went down");
    v.Choice("progress_mode", progress_mode, {"binary", "proportional"},
             "binary: 1 when the distance went down; proportional: the decrease / "
             "progress_scale_m");
    v.Field("progress_scale_m", progress_scale_m, "m", Range::LeftOpen(0, 1),
            "distance that counts as one unit of progress (proportional mode)");
    v.Field("step", step, "1", Range::Closed(-1e6, 0), "paid every step (a cost)");
    v.Field("fail", fail, "1", Range::Closed(-1e6, 0), "paid at a failure, which ends the attempt");
    v.Field("torque_balance", torque_balance, "1", Range::Closed(0, 1e6),
            "weight of the torque-balance term (0 = off)");
    v.Choice("torque_mode", torque_mode, {"delta", "penalty", "relative"},
             "delta: 1 when the torque difference went down (the paper); penalty: "
             "−D/torque_scale_nm; relative: −D/(mean |τ| + torque_scale_nm), a scale that "
             "follows the load");
    v.Field("torque_scale_nm", torque_scale_nm, "N·m", Range::LeftOpen(0, 1e3),
            "torque difference that counts as one unit (penalty mode)");
    v.Field("path", path, "1", Range::Closed(0, 1e6),
            "per-step cost on the distance to the gait path (off in the paper)");
    v.Field("path_scale_m", path_scale_m, "m", Range::LeftOpen(0, 1),
            "path distance that counts as one unit");
    v.Field("foot_angle", foot_angle, "1", Range::Closed(0, 1e6),
            "per-step cost on the foot link's angle from its home angle, squared (0 = off)");
    v.Field("foot_angle_scale_rad", foot_angle_scale_rad, "rad", Range::LeftOpen(0, 10),
            "foot angle from home that costs one unit");
  }
};

/// The discrete action set: every combination of one velocity level per joint (L levels → L³
/// actions). Action a decodes to levels (a / L², (a / L) mod L, a mod L) for joints (1, 2, 3).
struct ActionConfig {
  /// Each level within the limb's velocity limit (CheckTaskFitsLimb).
  std::vector<double> levels_rad_s{-0.5, 0.0, 0.5};

  template <class V>
  void Describe(V& v) {
    v.Field("levels_rad_s", levels_rad_s, "rad/s", base::Range::Closed(-100, 100),
            "per-joint speed levels; every combination is an action (3 levels → 27 actions)",
            base::Count{1, 9});
  }
  /// The levels are distinct. @throws base::RuleBroken.
  void Validate() const;
};

/// What the policy sees. The paper's 5 values are (angle of the vector endpoint→target in W, its
/// length, q1, q2, q3) scaled to about unit range: angle / π, length / distance_scale_m, q / π.
/// The 5-value state is not Markov: the limb keeps moving for a step after the command changes
/// (the joint speeds are hidden state), so two optional blocks may be appended.
struct StateConfig {
  /// ω1..ω3 / velocity_scale_rad_s (3 values).
  bool include_velocities{false};
  /// The previous step's joint speed command / velocity_scale_rad_s (3 values; zero after Reset).
  /// On a stiff limb this carries the same information as the velocities.
  bool include_previous_action{false};
  /// With include_previous_action, the last this many commands, newest first (3 values each):
  /// with a latency of k control periods the command that acts now was sent k steps ago, and a
  /// state without it is not Markov.
  int previous_actions{1};
  /// `angle`: the direction as angle / π in (−1, 1] (the paper's; it jumps from +1 to −1 when the
  /// target passes behind the endpoint); `cos_sin`: the direction as (cos, sin), two values that
  /// do not jump.
  std::string angle_encoding{"angle"};
  double distance_scale_m{0.02};
  double velocity_scale_rad_s{0.5};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Flag("include_velocities", include_velocities,
           "append the joint speeds ω1..ω3 to the paper's 5 values");
    v.Flag("include_previous_action", include_previous_action,
           "append the previous step's joint speed command");
    v.Field("previous_actions", previous_actions, "1", Range::Closed(1, 8),
            "with include_previous_action: how many past commands, newest first");
    v.Choice("angle_encoding", angle_encoding, {"angle", "cos_sin"},
             "direction to the target as angle/π (the paper) or as (cos, sin)");
    v.Field("distance_scale_m", distance_scale_m, "m", Range::LeftOpen(0, 1),
            "distance to the target that scales to 1");
    v.Field("velocity_scale_rad_s", velocity_scale_rad_s, "rad/s", Range::LeftOpen(0, 100),
            "joint speed that scales to 1");
  }

  /// The state vector's length for these options.
  int size() const;
};

/// The resolved-rate inverse-kinematics baseline (sim2d/ik_controller.h): q̇ = J⁺(kp·(p_target −
/// p) + v_ff) by damped least squares, clamped to the velocity limit, with optional null-space
/// torque balancing. The experiment file's `ik` section.
struct IkConfig {
  double kp_per_s{20.0};
  /// J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹.
  double damping_m{0.01};
  /// Further limited by the limb's velocity limit.
  double max_speed_rad_s{0.5};
  /// `points`: the target steps through the gait points as the env advances them; `track`: a
  /// reference moves along the gait path at path_speed_m_s with velocity feed-forward.
  std::string mode{"points"};
  double path_speed_m_s{0.05};
  /// The reference waits when the limb falls behind.
  double max_lead_m{0.01};
  /// q̇ += α(I − J⁺J)(−∇c), c the static torque difference (TorqueDifference of the analytic static
  /// torques).
  double null_space_gain{0.0};
  /// The cost is c(q) + w·|q − q_home|². Without it the balancing keeps folding the ankle back
  /// until the shank touches the ground (measured at 3 kg: interference in the third cycle at
  /// α = 0.2).
  double posture_weight_nm_per_rad2{0.3};
  /// Below it a barrier barrier_weight·(min_joint_height_m − y)² joins the null-space cost: the
  /// balancing folds the ankle back, which brings the shank down to the ground (measured at 7 kg:
  /// interference in the second cycle without it).
  double min_joint_height_m{0.04};
  double barrier_weight_nm_per_m2{1e4};
  /// A DQN-like controller.
  bool quantize{false};
  /// `impedance`: the whole motor command (docs/design.md §3) — the joint reference the IK
  /// integrates, its speed and the model's inverse-dynamics torque as τ_ff, so the motors' PD only
  /// corrects what the model misses; `velocity`: the joint speed through the host's velocity law,
  /// as the DQN commands (the baseline before issue 24).
  std::string command{"impedance"};
  /// `impedance`: the position sent leads the reference by this much of its speed, s — a command
  /// answers the state read one latency earlier and is held for a control period, so it should
  /// hold the reference of the middle of the time it acts (motor.latency_s + half a period).
  double reference_lead_s{0.007};
  /// `impedance`: the inertia feed-forward's q̈ through a first-order filter of this time constant,
  /// s: the path is a polyline, and each vertex turns the reference's velocity within one step,
  /// which unfiltered is a one-step torque spike. Chosen on seeds 1-3 (baseline_ik, null space
  /// on): 0 tracks at 0.21-0.25 mm with 0.24-0.34 N·m of ripple, 0.02 at 0.22-0.24 mm with
  /// 0.09-0.12, 0.05 at 0.32-0.35 mm with 0.06-0.07.
  double accel_filter_s{0.02};
  /// `impedance`: integral action on the joints' lag behind the reference, τ_I = λ·kp·∫(q_r − q)
  /// added to τ_ff, so what the model and the wire miss (friction, the payload, the fields'
  /// truncation) leaves no steady error; λ is per second, the joint's own kp scales it.
  double integral_per_s{2.0};
  /// `impedance`: |τ_I| at most this, N·m (a blocked joint does not wind it up).
  double integral_limit_nm{3.0};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("kp_per_s", kp_per_s, "1/s", Range::Closed(0, 1e3), "position gain");
    v.Field("damping_m", damping_m, "m", Range::Closed(0, 1),
            "damping λ of the damped least-squares inverse");
    v.Field("max_speed_rad_s", max_speed_rad_s, "rad/s", Range::LeftOpen(0, 100),
            "largest joint speed the controller commands");
    v.Choice("mode", mode, {"points", "track"},
             "points: step through the gait points; track: a reference moving along the gait");
    v.Field("path_speed_m_s", path_speed_m_s, "m/s", Range::LeftOpen(0, 10),
            "reference speed along the gait in track mode");
    v.Field("max_lead_m", max_lead_m, "m", Range::LeftOpen(0, 1),
            "how far the track reference may run ahead of the endpoint");
    v.Field("null_space_gain", null_space_gain, "rad/s per N·m/rad", Range::Closed(0, 100),
            "null-space torque-balancing gain α (0 = off)");
    v.Field("posture_weight_nm_per_rad2", posture_weight_nm_per_rad2, "N·m/rad²",
            Range::Closed(0, 1000),
            "weight of the pull towards the home posture in the null-space cost");
    v.Field("min_joint_height_m", min_joint_height_m, "m", Range::Closed(0, 1),
            "joints below this height are pushed up by the null-space cost's barrier");
    v.Field("barrier_weight_nm_per_m2", barrier_weight_nm_per_m2, "N·m/m²", Range::Closed(0, 1e8),
            "weight of the ground barrier in the null-space cost");
    v.Flag("quantize", quantize, "quantise the commands to actions.levels_rad_s");
    v.Choice("command", command, {"impedance", "velocity"},
             "impedance: joint position, speed and inverse-dynamics torque; velocity: the speed "
             "through the host's velocity law (as the DQN)");
    v.Field("reference_lead_s", reference_lead_s, "s", Range::Closed(0, 0.1),
            "impedance: the position sent leads the joint reference by this much of its speed");
    v.Field("accel_filter_s", accel_filter_s, "s", Range::Closed(0, 10),
            "impedance: time constant of the filter on the inertia feed-forward's acceleration");
    v.Field("integral_per_s", integral_per_s, "1/s", Range::Closed(0, 100),
            "impedance: integral action on the joints' lag, λ in τ_I = λ·kp·∫(q_ref − q) dt");
    v.Field("integral_limit_nm", integral_limit_nm, "N·m", Range::Closed(0, 1000),
            "impedance: the integral torque's bound per joint");
  }
};

/// The whole task: the sections above plus the attempt's rules. Its keys are the top-level
/// sections gait, ramp, reward, actions and state, and the rules' `task.*`.
struct TaskConfig {
  GaitConfig gait;
  RampConfig ramp;
  RewardConfig reward;
  ActionConfig actions;
  StateConfig state;

  double reach_threshold_m{0.005};
  double fail_distance_m{0.03};
  int max_steps_per_point{100};
  /// The home posture puts the endpoint on the first gait point and is the closest such posture to
  /// this one: thigh forward, knee bent backwards like a leg, foot down. Each within the limb's
  /// joint limits (CheckTaskFitsLimb).
  std::array<double, 3> home_hint_deg{30.0, -60.0, 30.0};
  /// Each attempt starts from another of the limb's postures on point 0: the hint moved by up to
  /// this much per joint, drawn by the env. 0: always the same posture.
  double home_spread_deg{0.0};
  /// false (the default): the gait goes on, so a completed cycle is a truncation and the learner
  /// should bootstrap from the state returned (which already shows the next cycle's first target).
  bool completion_is_terminal{false};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Section("gait", gait);
    v.Section("ramp", ramp);
    v.Section("reward", reward);
    v.Section("actions", actions);
    v.Section("state", state);
    v.Field("task.reach_threshold_m", reach_threshold_m, "m", Range::LeftOpen(0, 0.1),
            "a point counts as reached within this distance");
    v.Field("task.fail_distance_m", fail_distance_m, "m", Range::LeftOpen(0, 1),
            "the attempt fails further than this from the gait path");
    v.Field("task.max_steps_per_point", max_steps_per_point, "1", Range::Closed(1, 1e6),
            "the attempt fails (timeout) after this many steps on one point");
    v.Field("task.home_hint_deg", home_hint_deg, "deg", Range::Closed(-180, 180),
            "preferred posture for the home posture's IK solve");
    v.Field("task.home_spread_deg", home_spread_deg, "deg", Range::Closed(0, 90),
            "each attempt's home hint is moved by up to this per joint (0: one posture)");
    v.Flag("task.completion_is_terminal", completion_is_terminal,
           "a completed cycle is terminal for the learner (false: a truncation)");
  }
  /// The ramp's range of places fits in the stride. @throws base::RuleBroken.
  void Validate() const;
};

/// The task fits the limb: every action level within the limb's velocity limit, the home hint
/// within its joint limits. @throws base::RuleBroken.
void CheckTaskFitsLimb(const TaskConfig& task, const LimbConfig& limb);

}  // namespace sim2d
