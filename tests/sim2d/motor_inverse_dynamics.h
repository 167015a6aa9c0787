#pragma once
/// The reference the simulated motor torques are checked against (the Box2D and the plant tests).

#include <Eigen/Core>

#include "sim2d/dynamics.h"
#include "sim2d/limb.h"
#include "sim2d/motor.h"

namespace sim2d::testing {

/// The torques a joint needs for a measured motion: the limb's inverse dynamics at the step's
/// midpoint, plus what the motor spends on its rotor and loses to friction.
inline JointVector MotorInverseDynamics(const LimbDynamics& dyn, const MotorConfig& motor,
                                        const JointVector& q_mid, const JointVector& w_mid,
                                        const JointVector& accel) {
  return dyn.InverseDynamics(q_mid, w_mid, accel) +
         Eigen::Map<const JointVector>(motor.armature_kg_m2.data()).cwiseProduct(accel) +
         FrictionTorques(motor, w_mid);
}

}  // namespace sim2d::testing
