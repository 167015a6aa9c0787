#include "app/experiment.h"

#include <limits>

namespace app {
namespace {

using E = ExperimentConfig;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// An accessor for the field at the end of a member-pointer path: Path(&E::task, &TaskConfig::gait,
/// ...).
template <class... Members>
auto Path(Members... members) {
  return [=](E& e) -> decltype(auto) { return (e.*....*members); };
}

void AddLimb(Schema<E>& s) {
  using sim2d::LimbConfig;
  s.Add("limb.link_length_m", &E::limb, &LimbConfig::link_length_m, "m", Range::LeftOpen(0, 2),
        "link lengths hip→knee, knee→ankle, ankle→endpoint");
  s.Add("limb.link_mass_kg", &E::limb, &LimbConfig::link_mass_kg, "kg", Range::LeftOpen(0, 50),
        "link masses (uniform rods, motor housings included)");
  s.Add("limb.hip_height_m", &E::limb, &LimbConfig::hip_height_m, "m", Range::LeftOpen(0, 5),
        "height of the hip joint J1 above the ground line");
  s.Add("limb.joint_lower_deg", &E::limb, &LimbConfig::joint_lower_deg, "deg",
        Range::Closed(-180, 180), "lower joint limits q1, q2, q3");
  s.Add("limb.joint_upper_deg", &E::limb, &LimbConfig::joint_upper_deg, "deg",
        Range::Closed(-180, 180), "upper joint limits q1, q2, q3");
  s.Add("limb.torque_limit_nm", &E::limb, &LimbConfig::torque_limit_nm, "N·m",
        Range::LeftOpen(0, 1000), "peak motor torque");
  s.Add("limb.velocity_limit_rad_s", &E::limb, &LimbConfig::velocity_limit_rad_s, "rad/s",
        Range::LeftOpen(0, 100), "largest joint speed a command may ask for");

  using sim2d::LoadConfig;
  s.Add("load.mass_kg", &E::load, &LoadConfig::mass_kg, "kg", Range::Closed(0, 50),
        "payload mass at the endpoint");
  s.AddChoice("load.mode", &E::load, &LoadConfig::mode, {"fused", "force"},
              "fused: mass and inertia fused into link 3; force: only m·g at the endpoint");

  using sim2d::TerrainConfig;
  s.Add("terrain.gravity_m_s2", &E::terrain, &TerrainConfig::gravity_m_s2, "m/s²",
        Range::Closed(0, 50), "gravity along −y");
  s.Add("terrain.ramp_base_m", &E::terrain, &TerrainConfig::ramp_base_m, "m", Range::LeftOpen(0, 1),
        "ramp base length along x");
  s.Add("terrain.ramp_height_m", &E::terrain, &TerrainConfig::ramp_height_m, "m",
        Range::LeftOpen(0, 0.5), "ramp height");
  s.Add("terrain.ramp_run_m", &E::terrain, &TerrainConfig::ramp_run_m, "m", Range::LeftOpen(0, 0.5),
        "horizontal run of each of the ramp's slopes (at most half the base)");
}

void AddSim(Schema<E>& s) {
  using sim2d::ActuatorConfig;
  using sim2d::SimConfig;
  s.Add("sim.control_period_s", &E::sim, &SimConfig::control_period_s, "s", Range::LeftOpen(0, 0.1),
        "control period: one command is held this long");
  s.Add("sim.substeps", &E::sim, &SimConfig::substeps, "1", Range::Closed(1, 1000),
        "Box2D world steps per control step");
  s.Add("sim.velocity_iterations", &E::sim, &SimConfig::velocity_iterations, "1",
        Range::Closed(1, 100), "Box2D velocity iterations per world step");
  s.Add("sim.position_iterations", &E::sim, &SimConfig::position_iterations, "1",
        Range::Closed(1, 100), "Box2D position iterations per world step");
  s.Add("sim.settle_steps", &E::sim, &SimConfig::settle_steps, "1", Range::Closed(0, 1000),
        "control steps the limb holds its pose after a reset");
  s.Add("sim.link_radius_m", &E::sim, &SimConfig::link_radius_m, "m", Range::LeftOpen(0, 0.05),
        "radius of each link's collision capsule");
  s.Add("sim.terrain_skin_m", &E::sim, &SimConfig::terrain_skin_m, "m", Range::Closed(0, 0.02),
        "collision skin of the ground and the ramp");
  s.Add("sim.friction", &E::sim, &SimConfig::friction, "1", Range::Closed(0, 2),
        "Coulomb friction between links and terrain");
  s.Add("sim.limit_tolerance_deg", &E::sim, &SimConfig::limit_tolerance_deg, "deg",
        Range::Closed(0, 10), "a joint this close to a limit counts as at the limit");
  s.Add("sim.reset_rebuilds_world", &E::sim, &SimConfig::reset_rebuilds_world, "", Range{},
        "rebuild the Box2D world at every reset (attempts independent of the limb's history)");
  s.Add("sim.actuator.kp_nm_per_rad",
        Path(&E::sim, &SimConfig::actuator, &ActuatorConfig::kp_nm_per_rad), "N·m/rad",
        Range::Closed(0, 1e5), "position gains of the velocity servo, per joint");
  s.Add("sim.actuator.kd_nm_s_per_rad",
        Path(&E::sim, &SimConfig::actuator, &ActuatorConfig::kd_nm_s_per_rad), "N·m·s/rad",
        Range::LeftOpen(0, 1e4), "velocity gains of the velocity servo, per joint");
  s.Add("sim.actuator.bias_feedforward",
        Path(&E::sim, &SimConfig::actuator, &ActuatorConfig::bias_feedforward), "", Range{},
        "feed the model's gravity, Coriolis and load torques forward");
  s.Add("sim.actuator.windup_limit_factor",
        Path(&E::sim, &SimConfig::actuator, &ActuatorConfig::windup_limit_factor), "1",
        Range::Closed(1, 100), "largest position-reference lead, in units of torque_limit / kp");
}

void AddTask(Schema<E>& s) {
  using sim2d::GaitConfig;
  using sim2d::TaskConfig;
  const auto gait = [](auto member) { return Path(&E::task, &TaskConfig::gait, member); };
  s.AddChoice("gait.type", gait(&GaitConfig::type), {"cycloid", "ellipse", "points"},
              "the gait's shape: cycloid, half-ellipse swing, or the points of gait.points_file");
  s.Add("gait.stride_m", gait(&GaitConfig::stride_m), "m", Range::LeftOpen(0, 1),
        "stride length S along x");
  s.Add("gait.step_height_m", gait(&GaitConfig::step_height_m), "m", Range::LeftOpen(0, 0.5),
        "step height h of the swing above the stance line");
  s.Add("gait.stance_clearance_m", gait(&GaitConfig::stance_clearance_m), "m",
        Range::Closed(0, 0.1), "height of the stance line above the ground (and above the ramp)");
  s.Add("gait.center_x_m", gait(&GaitConfig::center_x_m), "m", Range::Closed(-1, 1),
        "x of the stride's centre in W (0 = under the hip)");
  s.Add("gait.points_per_cycle", gait(&GaitConfig::points_per_cycle), "1", Range::Closed(4, 2000),
        "target points per cycle");
  s.Add("gait.swing_fraction", gait(&GaitConfig::swing_fraction), "1", Range::Open(0, 1),
        "share of the points on the swing");
  s.AddChoice("gait.spacing", gait(&GaitConfig::spacing), {"arc_length", "phase"},
              "swing points at equal distances or at equal steps of the cycloid's phase");
  s.Add("gait.points_file", gait(&GaitConfig::points_file), "", Range{},
        "for type points: a CSV of x,y[,phase] lines in W, m");

  using sim2d::RampConfig;
  const auto ramp = [](auto member) { return Path(&E::task, &TaskConfig::ramp, member); };
  s.Add("ramp.enabled", ramp(&RampConfig::enabled), "", Range{}, "whether a ramp can appear");
  s.Add("ramp.appear_probability", ramp(&RampConfig::appear_probability), "1", Range::Closed(0, 1),
        "probability that the ramp appears during a cycle (while none is in place)");
  s.Add("ramp.x_margin_m", ramp(&RampConfig::x_margin_m), "m", Range::Closed(0, 0.5),
        "margin between the stride's ends and the range of the ramp's centre");
  s.Add("ramp.swing_margin_m", ramp(&RampConfig::swing_margin_m), "m", Range::Closed(0, 0.5),
        "how far ahead of and behind the ramp the swing is already lifted");

  using sim2d::RewardConfig;
  const auto reward = [](auto member) { return Path(&E::task, &TaskConfig::reward, member); };
  s.Add("reward.reach", reward(&RewardConfig::reach), "1", Range::Closed(0, 1e6),
        "paid when the target point is reached");
  s.Add("reward.progress", reward(&RewardConfig::progress), "1", Range::Closed(0, 1e6),
        "paid when the distance to the target went down");
  s.AddChoice(
      "reward.progress_mode", reward(&RewardConfig::progress_mode), {"binary", "proportional"},
      "binary: 1 when the distance went down; proportional: the decrease / progress_scale_m");
  s.Add("reward.progress_scale_m", reward(&RewardConfig::progress_scale_m), "m",
        Range::LeftOpen(0, 1), "distance that counts as one unit of progress (proportional mode)");
  s.Add("reward.step", reward(&RewardConfig::step), "1", Range::Closed(-1e6, 0),
        "paid every step (a cost)");
  s.Add("reward.fail", reward(&RewardConfig::fail), "1", Range::Closed(-1e6, 0),
        "paid at a failure, which ends the attempt");
  s.Add("reward.torque_balance", reward(&RewardConfig::torque_balance), "1", Range::Closed(0, 1e6),
        "weight of the torque-balance term (0 = off)");
  s.AddChoice(
      "reward.torque_mode", reward(&RewardConfig::torque_mode), {"delta", "penalty"},
      "delta: 1 when the torque difference went down (the paper); penalty: −D/torque_scale_nm");
  s.Add("reward.torque_scale_nm", reward(&RewardConfig::torque_scale_nm), "N·m",
        Range::LeftOpen(0, 1e3), "torque difference that counts as one unit (penalty mode)");
  s.Add("reward.path", reward(&RewardConfig::path), "1", Range::Closed(0, 1e6),
        "per-step cost on the distance to the gait path (off in the paper)");
  s.Add("reward.path_scale_m", reward(&RewardConfig::path_scale_m), "m", Range::LeftOpen(0, 1),
        "path distance that counts as one unit");

  using sim2d::ActionConfig;
  s.Add("actions.levels_rad_s", Path(&E::task, &TaskConfig::actions, &ActionConfig::levels_rad_s),
        "rad/s", Range::Closed(-100, 100),
        "per-joint speed levels; every combination is an action (3 levels → 27 actions)");

  using sim2d::StateConfig;
  const auto state = [](auto member) { return Path(&E::task, &TaskConfig::state, member); };
  s.Add("state.include_velocities", state(&StateConfig::include_velocities), "", Range{},
        "append the joint speeds ω1..ω3 to the paper's 5 values");
  s.Add("state.include_previous_action", state(&StateConfig::include_previous_action), "", Range{},
        "append the previous step's joint speed command");
  s.AddChoice("state.angle_encoding", state(&StateConfig::angle_encoding), {"angle", "cos_sin"},
              "direction to the target as angle/π (the paper) or as (cos, sin)");
  s.Add("state.distance_scale_m", state(&StateConfig::distance_scale_m), "m", Range::LeftOpen(0, 1),
        "distance to the target that scales to 1");
  s.Add("state.velocity_scale_rad_s", state(&StateConfig::velocity_scale_rad_s), "rad/s",
        Range::LeftOpen(0, 100), "joint speed that scales to 1");

  s.Add("task.reach_threshold_m", Path(&E::task, &TaskConfig::reach_threshold_m), "m",
        Range::LeftOpen(0, 0.1), "a point counts as reached within this distance");
  s.Add("task.fail_distance_m", Path(&E::task, &TaskConfig::fail_distance_m), "m",
        Range::LeftOpen(0, 1), "the attempt fails further than this from the gait path");
  s.Add("task.max_steps_per_point", Path(&E::task, &TaskConfig::max_steps_per_point), "1",
        Range::Closed(1, 1e6), "the attempt fails (timeout) after this many steps on one point");
  s.Add("task.home_hint_deg", Path(&E::task, &TaskConfig::home_hint_deg), "deg",
        Range::Closed(-180, 180), "preferred posture for the home posture's IK solve");
  s.Add("task.completion_is_terminal", Path(&E::task, &TaskConfig::completion_is_terminal), "",
        Range{}, "a completed cycle is terminal for the learner (false: a truncation)");
}

void AddIk(Schema<E>& s) {
  using sim2d::IkConfig;
  s.Add("ik.kp_per_s", &E::ik, &IkConfig::kp_per_s, "1/s", Range::Closed(0, 1e3), "position gain");
  s.Add("ik.damping_m", &E::ik, &IkConfig::damping_m, "m", Range::Closed(0, 1),
        "damping λ of the damped least-squares inverse");
  s.Add("ik.max_speed_rad_s", &E::ik, &IkConfig::max_speed_rad_s, "rad/s", Range::LeftOpen(0, 100),
        "largest joint speed the controller commands");
  s.AddChoice("ik.mode", &E::ik, &IkConfig::mode, {"points", "track"},
              "points: step through the gait points; track: a reference moving along the gait");
  s.Add("ik.path_speed_m_s", &E::ik, &IkConfig::path_speed_m_s, "m/s", Range::LeftOpen(0, 10),
        "reference speed along the gait in track mode");
  s.Add("ik.max_lead_m", &E::ik, &IkConfig::max_lead_m, "m", Range::LeftOpen(0, 1),
        "how far the track reference may run ahead of the endpoint");
  s.Add("ik.null_space_gain", &E::ik, &IkConfig::null_space_gain, "rad/s per N·m/rad",
        Range::Closed(0, 100), "null-space torque-balancing gain α (0 = off)");
  s.Add("ik.posture_weight_nm_per_rad2", &E::ik, &IkConfig::posture_weight_nm_per_rad2, "N·m/rad²",
        Range::Closed(0, 1000),
        "weight of the pull towards the home posture in the null-space cost");
  s.Add("ik.min_joint_height_m", &E::ik, &IkConfig::min_joint_height_m, "m", Range::Closed(0, 1),
        "joints below this height are pushed up by the null-space cost's barrier");
  s.Add("ik.barrier_weight_nm_per_m2", &E::ik, &IkConfig::barrier_weight_nm_per_m2, "N·m/m²",
        Range::Closed(0, 1e8), "weight of the ground barrier in the null-space cost");
  s.Add("ik.quantize", &E::ik, &IkConfig::quantize, "", Range{},
        "quantise the commands to actions.levels_rad_s");
}

void AddDqn(Schema<E>& s) {
  using agent::DqnConfig;
  s.Add("dqn.hidden", &E::dqn, &DqnConfig::hidden, "1", Range::Closed(1, 4096),
        "hidden layer widths, input → output");
  s.Add("dqn.lr", &E::dqn, &DqnConfig::lr, "1", Range::LeftOpen(0, 1), "Adam step size");
  s.Add("dqn.adam_beta1", &E::dqn, &DqnConfig::adam_beta1, "1", Range::RightOpen(0, 1),
        "Adam first-moment decay");
  s.Add("dqn.adam_beta2", &E::dqn, &DqnConfig::adam_beta2, "1", Range::RightOpen(0, 1),
        "Adam second-moment decay");
  s.Add("dqn.adam_epsilon", &E::dqn, &DqnConfig::adam_epsilon, "1", Range::LeftOpen(0, 1),
        "Adam's ε added to sqrt(v̂)");
  s.Add("dqn.max_grad_norm", &E::dqn, &DqnConfig::max_grad_norm, "1", Range::Closed(0, 1e6),
        "clip the gradient's L2 norm to this (0 = off)");
  s.Add("dqn.gamma", &E::dqn, &DqnConfig::gamma, "1", Range::Closed(0, 1), "discount per step");
  s.Add("dqn.huber_delta", &E::dqn, &DqnConfig::huber_delta, "1", Range::LeftOpen(0, 1e6),
        "Huber loss threshold δ");
  s.Add("dqn.double_dqn", &E::dqn, &DqnConfig::double_dqn, "", Range{},
        "Double DQN: the online network picks the next action, the target network scores it");
  s.Add("dqn.replay_capacity", &E::dqn, &DqnConfig::replay_capacity, "1", Range::Closed(1, 1e8),
        "replay memory capacity, transitions");
  s.Add("dqn.batch_size", &E::dqn, &DqnConfig::batch_size, "1", Range::Closed(1, 65536),
        "transitions per learning step");
  s.Add("dqn.learning_starts", &E::dqn, &DqnConfig::learning_starts, "1", Range::Closed(0, 1e12),
        "environment steps before the first learning step");
  s.Add("dqn.train_every", &E::dqn, &DqnConfig::train_every, "1", Range::Closed(1, 1e6),
        "learn every this many environment steps");
  s.Add("dqn.gradient_steps", &E::dqn, &DqnConfig::gradient_steps, "1", Range::Closed(1, 1000),
        "learning steps each time learning is due");
  s.AddChoice("dqn.target_update", &E::dqn, &DqnConfig::target_update, {"polyak", "hard"},
              "polyak: soft update after every learning step; hard: copy every target_sync_every");
  s.Add("dqn.tau", &E::dqn, &DqnConfig::tau, "1", Range::LeftOpen(0, 1), "Polyak averaging rate");
  s.Add("dqn.target_sync_every", &E::dqn, &DqnConfig::target_sync_every, "1", Range::Closed(1, 1e9),
        "hard-sync interval, learning steps");
  s.Add("dqn.epsilon_start", &E::dqn, &DqnConfig::epsilon_start, "1", Range::Closed(0, 1),
        "exploration rate at step 0");
  s.Add("dqn.epsilon_end", &E::dqn, &DqnConfig::epsilon_end, "1", Range::Closed(0, 1),
        "exploration rate from epsilon_decay_steps on");
  s.Add("dqn.epsilon_decay_steps", &E::dqn, &DqnConfig::epsilon_decay_steps, "1",
        Range::Closed(0, 1e12), "environment steps from epsilon_start to epsilon_end");
  s.AddChoice("dqn.epsilon_decay", &E::dqn, &DqnConfig::epsilon_decay, {"linear", "exponential"},
              "shape of the exploration schedule");
}

void AddRun(Schema<E>& s) {
  s.Add("seed", &E::seed, "", Range{}, "seed of every generator of the run");
  s.AddChoice("controller", &E::controller, {"dqn", "ik"},
              "dqn: learn a policy; ik: the damped-least-squares IK baseline (no training)");
  s.Add("policy_from", &E::policy_from, "", Range{},
        "run folder whose policy.ckpt is evaluated instead of training ({seed} = the seed)");
  s.Add("train.max_attempts", &E::train, &TrainConfig::max_attempts, "1", Range::Closed(0, 1e7),
        "attempts (gait cycles tried) at most");
  s.Add("train.max_steps", &E::train, &TrainConfig::max_steps, "1", Range::Closed(1, 1e10),
        "environment steps at most");
  s.Add("train.max_wall_s", &E::train, &TrainConfig::max_wall_s, "s", Range::Closed(0, 1e6),
        "wall-clock budget (0 = none)");
  s.Add("train.converge_window", &E::train, &TrainConfig::converge_window, "1",
        Range::Closed(1, 1e5), "converged = this many completed attempts in a row");
  s.Add("train.stop_when_solved", &E::train, &TrainConfig::stop_when_solved, "", Range{},
        "stop once converged and a greedy evaluation completed every cycle");
  s.Add("train.eval_every_attempts", &E::train, &TrainConfig::eval_every_attempts, "1",
        Range::Closed(0, 1e6), "greedy evaluation interval that keeps the best policy (0 = never)");
  s.Add("train.eval_cycles", &E::train, &TrainConfig::eval_cycles, "1", Range::Closed(1, 1000),
        "cycles of each greedy evaluation during training");
  s.Add("train.checkpoint_every_attempts", &E::train, &TrainConfig::checkpoint_every_attempts, "1",
        Range::Closed(1, 1e6), "last.ckpt interval, attempts");
  s.Add("train.checkpoint_replay", &E::train, &TrainConfig::checkpoint_replay, "", Range{},
        "keep the replay memory in last.ckpt (exact --resume)");
  s.Add("eval.cycles", &E::eval, &EvalConfig::cycles, "1", Range::Closed(1, 100000),
        "final evaluation cycles, chained while they complete");
  s.Add("eval.seed_offset", &E::eval, &EvalConfig::seed_offset, "", Range{},
        "added to the seed for the evaluation's generator");
  s.Add("output.figures", &E::output, &OutputConfig::figures, "", Range{},
        "draw the run's figures");
  s.Add("render.video", &E::render, &render::RunFigureOptions::video, "", Range{},
        "render figures/rollout.mp4");
  s.Add("render.video_every_n_steps", &E::render, &render::RunFigureOptions::video_every_n_steps,
        "1", Range::Closed(1, 100), "one video frame every this many control steps");
  s.Add("render.learning_window", &E::render, &render::RunFigureOptions::learning_window, "1",
        Range::Closed(1, 100000), "attempts in the learning curve's moving completion window");
  s.Add("output.eval_log_cycles", &E::output, &OutputConfig::eval_log_cycles, "1",
        Range::Closed(1, 100000), "evaluation cycles written to eval.csv");
}

void AddReal(Schema<E>& s) {
  s.Add("real.can_id", &E::real_joints, &RealJointsConfig::can_id, "", Range::Closed(1, 255),
        "CAN id of each joint's motor, J1 J2 J3");
  s.Add("real.direction", &E::real_joints, &RealJointsConfig::direction, "", Range::Closed(-1, 1),
        "+1: the motor turns its joint counter-clockwise; −1: clockwise");
  s.Add("real.gear_ratio", &E::real_joints, &RealJointsConfig::gear_ratio, "1",
        Range::Closed(0.01, 1000), "motor angle per joint angle");
  s.Add("real.zero_offset_rad", &E::real_joints, &RealJointsConfig::zero_offset_rad, "rad",
        Range::Closed(-6.2832, 6.2832), "joint angle at which each motor reads zero");
  s.Add("real.soft_lower_deg", &E::real_joints, &RealJointsConfig::soft_lower_deg, "deg",
        Range::Closed(-180, 180), "soft lower joint limits: never commanded past");
  s.Add("real.soft_upper_deg", &E::real_joints, &RealJointsConfig::soft_upper_deg, "deg",
        Range::Closed(-180, 180), "soft upper joint limits: never commanded past");
  s.Add("real.master_can_id", &E::real_joints, &RealJointsConfig::master_can_id, "",
        Range::Closed(0, 2047), "CAN id the motors reply to");
  const auto motor = [](auto member) {
    return Path(&E::real_joints, &RealJointsConfig::motor, member);
  };
  using hw::MotorModel;
  s.Add("real.motor.name", motor(&MotorModel::name), "", Range{}, "motor model (for logs)");
  s.Add("real.motor.p_min_rad", motor(&MotorModel::p_min_rad), "rad", Range::Closed(-1000, 1000),
        "position range of the protocol, low end");
  s.Add("real.motor.p_max_rad", motor(&MotorModel::p_max_rad), "rad", Range::Closed(-1000, 1000),
        "position range, high end");
  s.Add("real.motor.v_min_rad_s", motor(&MotorModel::v_min_rad_s), "rad/s",
        Range::Closed(-1000, 1000), "velocity range, low end");
  s.Add("real.motor.v_max_rad_s", motor(&MotorModel::v_max_rad_s), "rad/s",
        Range::Closed(-1000, 1000), "velocity range, high end");
  s.Add("real.motor.kp_min", motor(&MotorModel::kp_min), "N·m/rad", Range::Closed(0, 1e4),
        "kp range, low end");
  s.Add("real.motor.kp_max", motor(&MotorModel::kp_max), "N·m/rad", Range::Closed(0, 1e4),
        "kp range, high end");
  s.Add("real.motor.kd_min", motor(&MotorModel::kd_min), "N·m·s/rad", Range::Closed(0, 1000),
        "kd range, low end");
  s.Add("real.motor.kd_max", motor(&MotorModel::kd_max), "N·m·s/rad", Range::Closed(0, 1000),
        "kd range, high end");
  s.Add("real.motor.t_min_nm", motor(&MotorModel::t_min_nm), "N·m", Range::Closed(-1000, 1000),
        "torque range, low end");
  s.Add("real.motor.t_max_nm", motor(&MotorModel::t_max_nm), "N·m", Range::Closed(-1000, 1000),
        "torque range, high end");

  using hw::CanLimbConfig;
  s.Add("real.velocity_limit_rad_s", &E::real, &CanLimbConfig::velocity_limit_rad_s, "rad/s",
        Range::LeftOpen(0, 100), "speed clamp on every command to the real limb");
  s.Add("real.kp_nm_per_rad", &E::real, &CanLimbConfig::kp_nm_per_rad, "N·m/rad",
        Range::Closed(0, 1e4),
        "joint-side position gain of the velocity law (0: pure velocity mode)");
  s.Add("real.kd_nm_s_per_rad", &E::real, &CanLimbConfig::kd_nm_s_per_rad, "N·m·s/rad",
        Range::LeftOpen(0, 1e4), "joint-side velocity gain (within the motor's kd range × gear²)");
  s.Add("real.bias_feedforward", &E::real, &CanLimbConfig::bias_feedforward, "", Range{},
        "send the model's gravity, Coriolis and load torque as τ_ff");
  s.Add("real.windup_limit_factor", &E::real, &CanLimbConfig::windup_limit_factor, "1",
        Range::Closed(1, 100), "largest position-reference lead, in units of torque_limit / kp");
  s.Add("real.stale_periods", &E::real, &CanLimbConfig::stale_periods, "1", Range::Closed(1, 100),
        "commands a motor may leave unanswered before the limb stops");
  s.Add("real.startup_timeout_s", &E::real, &CanLimbConfig::startup_timeout_s, "s",
        Range::LeftOpen(0, 10), "how long startup waits for every motor");
  s.Add("real.homing_speed_rad_s", &E::real, &CanLimbConfig::homing_speed_rad_s, "rad/s",
        Range::LeftOpen(0, 100), "speed cap of the homing move");
  s.Add("real.homing_gain_1_s", &E::real, &CanLimbConfig::homing_gain_1_s, "1/s",
        Range::LeftOpen(0, 100), "homing speed per radian of error");
  s.Add("real.homing_tolerance_deg", &E::real, &CanLimbConfig::homing_tolerance_deg, "deg",
        Range::LeftOpen(0, 10), "homing ends within this of the home posture");
  s.Add("real.homing_timeout_s", &E::real, &CanLimbConfig::homing_timeout_s, "s",
        Range::LeftOpen(0, 600), "homing that takes longer stops the limb");
  s.Add("real.stop_hold_s", &E::real, &CanLimbConfig::stop_hold_s, "s", Range::Closed(0, 1),
        "zero velocity is held this long before motor mode is exited on a stop");
  s.Add("real.reply_jump_margin_rad", &E::real, &CanLimbConfig::reply_jump_margin_rad, "rad",
        Range::Closed(0, 10),
        "a reply that jumps further than the speed range allows (+ this) is dropped");

  using hw::EmulatorConfig;
  s.Add("emulator.limp_timeout_s", &E::emulator, &EmulatorConfig::limp_timeout_s, "s",
        Range::Closed(0.001, 10),
        "a motor goes limp this long after its last command (firmware: 25 ms)");
  s.Add("emulator.long_replies", &E::emulator, &EmulatorConfig::long_replies, "", Range{},
        "8-byte replies with temperature and error code");
  s.Add("emulator.temperature_c", &E::emulator, &EmulatorConfig::temperature_c, "°C",
        Range::Closed(-20, 127), "temperature the emulated motors report");
}

Schema<E> BuildSchema() {
  Schema<E> s;
  AddRun(s);
  AddLimb(s);
  AddSim(s);
  AddTask(s);
  AddIk(s);
  AddDqn(s);
  AddReal(s);
  s.SetValidator([](const E& e) {
    e.limb.Validate();
    e.load.Validate();
    e.terrain.Validate();
    e.sim.Validate();
    e.task.Validate();
    e.ik.Validate();
    e.dqn.Validate();
    e.render.Validate();
    MakeCanLimbConfig(e).Validate();
    MakeEmulatorConfig(e).Validate();
  });
  return s;
}

}  // namespace

const Schema<ExperimentConfig>& ExperimentSchema() {
  static const Schema<ExperimentConfig> schema = BuildSchema();
  return schema;
}

Experiment<ExperimentConfig> LoadExperiment(const std::string& path,
                                            const std::vector<std::string>& overrides) {
  return ExperimentSchema().Load(path, overrides);
}

std::string EmitExperiment(const ExperimentConfig& config, const std::string& name,
                           const std::string& description) {
  return ExperimentSchema().Emit(config, name, description);
}

namespace {

std::array<hw::JointCanConfig, sim2d::kNumJoints> JointsOf(const RealJointsConfig& r) {
  if (r.can_id.size() != 3)
    throw std::invalid_argument("real.can_id: expected 3 CAN ids (J1 J2 J3)");
  if (r.direction.size() != 3)
    throw std::invalid_argument("real.direction: expected 3 values (J1 J2 J3)");
  std::array<hw::JointCanConfig, sim2d::kNumJoints> joints;
  for (int i = 0; i < sim2d::kNumJoints; ++i) {
    if (r.direction[i] != 1 && r.direction[i] != -1) {
      throw std::invalid_argument("real.direction: expected +1 or -1 for J" +
                                  std::to_string(i + 1));
    }
    joints[i].can_id = static_cast<std::uint32_t>(r.can_id[i]);
    joints[i].direction = r.direction[i];
    joints[i].gear_ratio = r.gear_ratio[i];
    joints[i].zero_offset_rad = r.zero_offset_rad[i];
    joints[i].soft_lower_deg = r.soft_lower_deg[i];
    joints[i].soft_upper_deg = r.soft_upper_deg[i];
    joints[i].motor = r.motor;
  }
  return joints;
}

}  // namespace

hw::CanLimbConfig MakeCanLimbConfig(const ExperimentConfig& config) {
  hw::CanLimbConfig c = config.real;
  c.joints = JointsOf(config.real_joints);
  c.master_can_id = static_cast<std::uint32_t>(config.real_joints.master_can_id);
  c.control_period_s = config.sim.control_period_s;
  c.limb = config.limb;
  c.load = config.load;
  c.gravity_m_s2 = config.terrain.gravity_m_s2;
  return c;
}

hw::EmulatorConfig MakeEmulatorConfig(const ExperimentConfig& config) {
  hw::EmulatorConfig c = config.emulator;
  c.joints = JointsOf(config.real_joints);
  c.master_can_id = static_cast<std::uint32_t>(config.real_joints.master_can_id);
  c.seed = DeriveSeed(config.seed, 7);
  return c;
}

std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  // SplitMix64 of the pair: streams of one seed are decorrelated, and nearby seeds are too.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace app
