#include "app/pose_command.h"

#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/lab/experiment.h"
#include "app/lab/sim_task.h"
#include "app/lab/usage_error.h"
#include "sim2d/engines/engines.h"
#include "sim2d/kinematics.h"

namespace app {
namespace {

/// Control steps the pose is held after the limb's own settling, at most.
constexpr int kMaxHoldSteps = 2000;
/// The hold ends when no torque changes by more than this from one step to the next, N·m.
constexpr double kSettledTorqueChange_nm = 1e-6;

sim2d::JointVector ParseDegrees(const std::string& text) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v)) {
      throw lab::UsageError("--q-deg '" + text + "': '" + item +
                            "' is not a number (expected A,B,C in degrees)");
    }
    values.push_back(v);
  }
  if (values.size() != 3) {
    throw lab::UsageError("--q-deg '" + text + "': expected three angles A,B,C in degrees, got " +
                          std::to_string(values.size()));
  }
  return sim2d::JointVector(values[0], values[1], values[2]) * (std::numbers::pi / 180.0);
}

nlohmann::json ToJson(const Eigen::Vector2d& v) {
  return {v.x(), v.y()};
}
nlohmann::json ToJson(const sim2d::JointVector& v) {
  return {v[0], v[1], v[2]};
}

}  // namespace

int PoseCommand(const PoseOptions& options) {
  const sim2d::JointVector q = ParseDegrees(options.q_deg);
  std::vector<std::string> sets = options.sets;
  if (options.load_kg) sets.push_back("load.mass_kg=" + base::FormatNumber(*options.load_kg));
  const lab::ExperimentConfig config = lab::LoadConfigOrDefaults(options.experiment, sets);
  for (int i = 0; i < sim2d::kNumJoints; ++i) {
    const double deg = q[i] * 180.0 / std::numbers::pi;
    if (deg <= config.limb.joint_lower_deg[i] || deg >= config.limb.joint_upper_deg[i]) {
      std::ostringstream msg;
      msg << "--q-deg: q" << i + 1 << " = " << deg << " deg is outside the joint limits ("
          << config.limb.joint_lower_deg[i] << ", " << config.limb.joint_upper_deg[i]
          << ") deg (limb.joint_lower_deg / limb.joint_upper_deg)";
      throw lab::UsageError(msg.str());
    }
  }

  const std::unique_ptr<sim2d::Plant> plant =
      sim2d::engines::MakePlant(config.engine, config.sim, config.limb, config.load, config.terrain,
                                config.motor, lab::MotorWire(config), config.sensor);
  sim2d::Plant& limb = *plant;
  limb.Reset(q);
  limb.Command(sim2d::JointVector::Zero());
  sim2d::JointVector previous = limb.state().tau_nm;
  int held = 0;
  for (; held < kMaxHoldSteps; ++held) {
    limb.Advance();
    const sim2d::JointVector tau = limb.state().tau_nm;
    const bool settled = (tau - previous).cwiseAbs().maxCoeff() < kSettledTorqueChange_nm;
    previous = tau;
    if (settled) break;
  }
  const sim2d::LimbState& state = limb.state();

  nlohmann::json out;
  out["q_rad"] = ToJson(state.q_rad);
  out["endpoint_m"] = ToJson(state.endpoint_W_m());
  out["torque_nm"] = ToJson(state.tau_nm);
  out["analytic_torque_nm"] = ToJson(
      sim2d::StaticTorques(config.limb, config.load, config.terrain.gravity_m_s2, state.q_rad));
  nlohmann::json links = nlohmann::json::array();
  for (const sim2d::LinkInfo& link : sim2d::LinkDescriptions(config.limb)) {
    links.push_back(
        {{"length_m", link.length_m}, {"mass_kg", link.mass_kg}, {"com_m", link.com_m}});
  }
  out["links"] = links;
  out["hip_m"] = ToJson(state.p_W_m[0]);
  out["load_kg"] = config.load.mass_kg;
  out["load_mode"] = config.load.mode;
  out["settle_steps"] = config.sim.settle_steps + held + 1;
  out["interference"] = sim2d::ToString(state.interference);
  nlohmann::json contacts = nlohmann::json::array();
  const char* names[] = {"link1", "link2", "link3"};
  for (int i = 0; i < sim2d::kNumJoints; ++i) {
    if (state.contacts.ground[i]) contacts.push_back(std::string(names[i]) + ":ground");
    if (state.contacts.ramp[i]) contacts.push_back(std::string(names[i]) + ":ramp");
  }
  if (state.contacts.self) contacts.push_back("link1:link3");
  out["contacts"] = contacts;
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace app
