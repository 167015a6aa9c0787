#pragma once
/// The gait tracking task as a reinforcement-learning environment (docs/design.md §4) over any
/// `Limb`: the state, the discrete actions, the reward's terms, attempts, failures and the ramp
/// re-planning.
///
///     sim2d::TrackingEnv env(limb, limb_config, terrain, task, seed);
///     Eigen::VectorXd s = env.Reset();
///     for (;;) {
///       const sim2d::StepResult r = env.Step(action);  // or StepCommand(q̇) for a continuous
///       controller if (r.done()) break;  // bootstrap from r.state unless r.terminal
///     }
///     if (env.cycle_completed()) s = env.ContinueNextCycle();  // multi-cycle evaluation

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim2d/gait.h"
#include "sim2d/limb.h"
#include "sim2d/limb_config.h"
#include "sim2d/task_config.h"

namespace sim2d {

/// Why an attempt ended early (the run folder's `fail_cause`).
enum class FailCause {
  kNone,
  kInterference,  ///< the limb's interference flag (a link other than the foot on the terrain, ...)
  kTooFar,        ///< the endpoint further than task.fail_distance_m from the gait path
  kRamp,          ///< link 3 (the foot) touches the ramp: it hit the obstacle
  kTimeout,       ///< more than task.max_steps_per_point steps on one target point
};
inline constexpr int kNumFailCauses = static_cast<int>(FailCause::kTimeout) + 1;

/// `none`, `interference`, `too_far`, `ramp`, `timeout`.
const char* ToString(FailCause cause);

/// The mean over the three motor pairs of | |τi| − |τj| | (docs/design.md §5), N·m.
double TorqueDifference(const JointVector& tau_nm);
/// The per-pair values | |τi| − |τj| | in the order [J1J2, J2J3, J1J3], N·m.
std::array<double, 3> TorqueDifferencePairs(const JointVector& tau_nm);

/// Each reward term's contribution this step (weight × feature; 0 when the term is off or did
/// not fire). Their sum is the step's reward.
struct RewardTerms {
  double reach = 0.0;
  double progress = 0.0;
  double step = 0.0;
  double fail = 0.0;
  double torque_balance = 0.0;
  double path = 0.0;
  double foot_angle = 0.0;

  double total() const {
    return reach + progress + step + fail + torque_balance + path + foot_angle;
  }

  /// The terms' names in declaration order, the order of values(): the `reward_<name>` columns of
  /// train.csv and eval.csv (docs/run-folder.md) and keys of Python's info dict.
  static constexpr std::size_t kNumTerms = 7;
  static constexpr std::array<const char*, kNumTerms> kNames{
      "reach", "progress", "step", "fail", "torque_balance", "path", "foot_angle"};
  std::array<double, kNumTerms> values() const {
    return {reach, progress, step, fail, torque_balance, path, foot_angle};
  }
  /// Adds `other` term by term (an attempt's terms are the sums of its steps').
  RewardTerms& operator+=(const RewardTerms& other) {
    reach += other.reach;
    progress += other.progress;
    step += other.step;
    fail += other.fail;
    torque_balance += other.torque_balance;
    path += other.path;
    foot_angle += other.foot_angle;
    return *this;
  }
};

/// What happened in one step, for logs (eval.csv) and metrics.
struct StepInfo {
  RewardTerms terms;
  bool reached = false;          ///< the target was reached this step
  bool cycle_completed = false;  ///< the closing point N was reached this step
  FailCause fail_cause = FailCause::kNone;
  Interference interference = Interference::kNone;  ///< the limb's flag, whatever the cause
  int cycle = 0;                                    ///< 0-based cycle since Reset
  int step = 0;                 ///< 0-based step within the cycle (this step's index)
  int point = 1;                ///< index (1..N) of the target pursued this step, within the cycle
  Phase phase = Phase::kSwing;  ///< that target's phase
  Eigen::Vector2d target_W_m = Eigen::Vector2d::Zero();    ///< that target, m
  Eigen::Vector2d endpoint_W_m = Eigen::Vector2d::Zero();  ///< endpoint after the step, m
  double distance_m = 0.0;       ///< endpoint to that target after the step, m
  double path_err_m = 0.0;       ///< endpoint to the gait path after the step, m
  double ground_offset_m = 0.0;  ///< x_G = x_W + ground_offset_m (cycles included)
  JointVector omega_cmd_rad_s = JointVector::Zero();  ///< the joint speed command applied
  JointVector tau_nm = JointVector::Zero();           ///< motor torques over the step, N·m
  double torque_diff_nm = 0.0;                        ///< TorqueDifference(tau_nm)
  std::array<double, 3> torque_diff_pairs_nm{};       ///< TorqueDifferencePairs(tau_nm)
  Contacts contacts;
  bool ramp_appeared = false;  ///< the ramp appeared after this step (the plan changed)
};

/// The result of one step.
struct StepResult {
  Eigen::VectorXd state;  ///< the state after the step (showing the next target after a reach)
  double reward = 0.0;
  /// The episode ended in a state with no future: a failure other than a timeout (and a completed
  /// cycle when task.completion_is_terminal). The learner must not bootstrap.
  bool terminal = false;
  /// The episode ended by a limit, not by the task: a timeout, and a completed cycle unless
  /// task.completion_is_terminal. The learner should bootstrap from `state`.
  bool truncated = false;
  StepInfo info;

  bool done() const { return terminal || truncated; }
};

/// The tracking environment. Not copyable (it drives one limb). All randomness (the ramp) comes
/// from its own generator, seeded at construction; the same seed and actions give the same results.
class TrackingEnv {
 public:
  /// Checks `task` and its fit to the limb (base::Check, CheckTaskFitsLimb) and solves the home
  /// posture (an IK solve on the limb's kinematics).
  /// @throws base::InvalidField naming the key for a bad config, std::invalid_argument for a first
  ///         gait point the limb cannot reach; std::runtime_error for an unreadable points file.
  TrackingEnv(Limb& limb, const LimbConfig& limb_config, const TerrainConfig& terrain,
              const TaskConfig& task, std::uint64_t seed);
  TrackingEnv(const TrackingEnv&) = delete;
  TrackingEnv& operator=(const TrackingEnv&) = delete;

  /// The gait of the attempts from the next Reset on (a training spread of gaits), checked against
  /// the limb as the constructor checks task.gait. @throws as the constructor.
  void SetGait(const GaitConfig& gait);
  /// The torque-balance term's weight from the next step on: reward.torque_balance × `scale` ≥ 0
  /// (a schedule that brings the term in once tracking holds). 1 at construction.
  void SetTorqueBalanceScale(double scale);
  double torque_balance_scale() const { return torque_balance_scale_; }
  /// Starts an attempt: removes the ramp, restores the nominal gait, re-poses the limb at the home
  /// posture (the endpoint on gait point 0) and targets point 1. Returns the state.
  Eigen::VectorXd Reset();
  /// One control step with discrete action `action` ∈ [0, num_actions()).
  StepResult Step(int action);
  /// One control step with a continuous joint speed command (rad/s), clamped to the limb's velocity
  /// limit; for controllers other than the DQN.
  StepResult StepCommand(const JointVector& omega_cmd_rad_s);
  /// One control step under a whole joint reference (Limb::CommandReference: position, speed and
  /// feed-forward torque), its speed clamped to the limb's velocity limit; for a controller that
  /// plans the joints' motion itself (the IK baseline). The step's command (StepInfo's
  /// omega_cmd_rad_s, the state's previous commands) is the reference's speed.
  StepResult StepReference(const JointReference& reference);
  /// After a step that completed a cycle: goes on into the next cycle without re-posing the limb
  /// (ground offset advanced, target point 1, the ramp kept and the whole plan over it; with
  /// ramp.per_cycle the ramp leaves once the foot is clear and the cycle draws its own). Returns
  /// the state. Asserts that the last step completed a cycle.
  Eigen::VectorXd ContinueNextCycle();

  /// The joint speed command of action `action`, rad/s.
  JointVector DecodeAction(int action) const;
  int num_actions() const { return num_actions_; }
  int state_size() const { return task_.state.size(); }

  /// The current cycle's plan: N + 1 points (re-planned over the ramp where it applies).
  /// The state of the env's generator (the ramp's draws) as text, and restoring it: a training run
  /// that stops between checkpoints resumes with the draws it would have made.
  std::string generator_state() const;
  /// @throws std::invalid_argument if `state` is not a generator_state() text.
  void SetGeneratorState(const std::string& state);
  const std::vector<GaitPoint>& plan() const { return plan_; }
  /// The nominal (ramp-free) cycle.
  const Gait& gait() const { return gait_; }
  /// The polyline through plan() (for the path error and the tracking metric).
  const GaitPath& path() const { return path_; }
  /// The ramp in place, if any.
  const std::optional<RampGeometry>& ramp() const { return ramp_; }
  /// Index (1..N) of the current target in plan() (N after a completed cycle).
  int target_index() const { return target_; }
  const GaitPoint& target() const { return plan_[target_]; }
  /// 0-based cycle since Reset.
  int cycle() const { return cycle_; }
  /// Ground offset at the start of the current cycle, m.
  double cycle_ground_offset_m() const { return cycle_offset_m_; }
  /// The last step completed a cycle (ContinueNextCycle is allowed).
  bool cycle_completed() const { return completed_; }
  /// The home posture, rad: its endpoint is gait point 0. With task.home_spread_deg each Reset
  /// starts from another posture on point 0 instead (DrawHomePosture).
  const JointVector& q_home_rad() const { return q_home_; }
  const LimbState& limb_state() const { return limb_.state(); }
  const TaskConfig& config() const { return task_; }
  Limb& limb() { return limb_; }
  /// The limb's control period (one step), s.
  double control_period_s() const { return limb_.control_period_s(); }
  /// Failures since construction, indexed by FailCause (kNone counts completed cycles).
  const std::array<std::int64_t, kNumFailCauses>& fail_counts() const { return fail_counts_; }

  /// The state vector for the current limb state and target (as Reset and Step return it).
  Eigen::VectorXd State() const;

 private:
  // The posture an attempt starts from: q_home, or with task.home_spread_deg the posture on point
  // 0 nearest a hint moved at random within the spread (q_home if that has no solution).
  JointVector DrawHomePosture();
  // The home posture of `gait`: its point 0 solved from task.home_hint_deg.
  JointVector HomeFor(const Gait& gait) const;
  void StartCycle();
  bool MaybePlaceRamp();
  // With ramp.per_cycle: removes the last cycle's ramp once the point just reached and the target
  // are those of the nominal gait (the rest of the cycle is re-planned without it).
  void MaybeRemovePassedRamp();
  std::vector<GaitPoint> FullPlan() const;
  double GroundOffsetAt(const Eigen::Vector2d& p_W_m) const;
  Eigen::VectorXd StateFor(const Eigen::Vector2d& target_W_m) const;
  // One step under the speed command, or under `reference` (whose speed is the command) if given.
  StepResult Advance(const JointVector& omega_cmd_rad_s, const JointReference* reference = nullptr);

  Limb& limb_;
  LimbConfig limb_config_;
  TerrainConfig terrain_;
  TaskConfig task_;
  Gait gait_;
  std::mt19937_64 rng_;
  int num_actions_ = 0;
  JointVector q_home_ = JointVector::Zero();

  std::vector<GaitPoint> plan_;
  GaitPath path_;
  std::optional<RampGeometry> ramp_;
  int ramp_point_ = -1;  // target index at which the ramp appears this cycle, −1 = not this cycle
  bool ramp_leaving_ = false;  // the ramp in place is the last cycle's (ramp.per_cycle)
  int target_ = 1;
  int cycle_ = 0;
  int step_in_cycle_ = 0;
  int steps_on_point_ = 0;
  double cycle_offset_m_ = 0.0;
  bool completed_ = false;
  bool done_ = false;
  // The last state.previous_actions commands, newest at commands_[newest_].
  std::vector<JointVector> commands_;
  int newest_ = 0;
  double last_torque_diff_nm_ = 0.0;
  double torque_balance_scale_ = 1.0;
  std::array<std::int64_t, kNumFailCauses> fail_counts_{};
};

/// The home posture: a joint configuration whose endpoint is p_W_m, the closest such one to q_hint
/// (damped least squares with the hint pulled through the null space). Returns nullopt when the
/// solve does not reach p within 1 µm inside the joint limits.
std::optional<JointVector> SolveHomePosture(const LimbConfig& limb, const Eigen::Vector2d& p_W_m,
                                            const JointVector& q_hint_rad);

}  // namespace sim2d
