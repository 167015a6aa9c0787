#pragma once
// Test helper: what every failure of a limb in motor mode must leave on the wire.

#include <cmath>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "hw/can_frame.h"
#include "hw/mit_protocol.h"
#include "hw/motor_protocol.h"

namespace hw::testing {

/// One LSB of the AK80-9's velocity field, rad/s: a "zero" command decodes within it of 0.
inline constexpr double kSpeedStep = 100.0 / 4095.0;

/// Checks that `received` (the frames the motors received, in order) holds for each of the three
/// motors a zero-velocity command, then "exit motor mode" (the protocol's disable), and nothing
/// after the exit. The frames are read as `protocol` (by default MIT on the default bus) decodes
/// them.
inline void ExpectZeroVelocityThenExit(
    const std::vector<CanFrame>& received,
    const MotorProtocol& protocol = MitProtocol(MotorBusConfig{}, sim2d::MotorConfig{})) {
  for (int joint = 0; joint < 3; ++joint) {
    bool zero = false, exit = false, after_exit = false;
    for (const CanFrame& frame : received) {
      const MotorRequest request = protocol.DecodeRequest(frame);
      if (request.joint != joint || request.kind == MotorRequest::Kind::kMalformed) continue;
      if (exit) after_exit = true;
      if (request.kind == MotorRequest::Kind::kDisable) {
        exit = zero;  // counts only after a zero-velocity command
      } else if (request.kind == MotorRequest::Kind::kCommand) {
        zero = std::abs(request.command.omega_ref_rad_s) <= kSpeedStep;
      }
    }
    EXPECT_TRUE(zero) << "motor " << joint + 1 << ": no zero-velocity command";
    EXPECT_TRUE(exit) << "motor " << joint + 1 << ": no exit motor mode after it";
    EXPECT_FALSE(after_exit) << "motor " << joint + 1 << ": frames after exit";
  }
}

}  // namespace hw::testing
