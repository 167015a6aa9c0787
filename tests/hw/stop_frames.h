#pragma once
// Test helper: what every failure of a limb in motor mode must leave on the wire.

#include <cmath>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "hw/can_frame.h"
#include "hw/mit_protocol.h"

namespace hw::testing {

/// One LSB of the AK80-9's velocity field, rad/s: a "zero" command decodes within it of 0.
inline constexpr double kSpeedStep = 100.0 / 4095.0;

/// Checks that `received` (the frames the motors received, in order) holds for each of the motors
/// 1–3 a zero-velocity command, then "exit motor mode", and nothing after the exit.
inline void ExpectZeroVelocityThenExit(const std::vector<CanFrame>& received) {
  for (uint32_t id = 1; id <= 3; ++id) {
    bool zero = false, exit = false, after_exit = false;
    for (const CanFrame& frame : received) {
      if (frame.can_id() != id || frame.len != kMitCommandLen || frame.error()) continue;
      const std::span<const uint8_t> data(frame.data.data(), kMitCommandLen);
      if (exit) after_exit = true;
      if (ClassifySpecial(data) == MitSpecial::kExitMotorMode) {
        exit = zero;  // counts only after a zero-velocity command
      } else if (!ClassifySpecial(data)) {
        zero = std::abs(UnpackCommand(data, sim2d::MotorRanges{}).v_rad_s) <= kSpeedStep;
      }
    }
    EXPECT_TRUE(zero) << "motor " << id << ": no zero-velocity command";
    EXPECT_TRUE(exit) << "motor " << id << ": no exit motor mode after it";
    EXPECT_FALSE(after_exit) << "motor " << id << ": frames after exit";
  }
}

}  // namespace hw::testing
