#pragma once
/// `gaitlab emulate` and `gaitlab real` (docs/design.md §8): the simulated limb behind the motor
/// protocol, and a trained policy on a limb over CAN.

#include <optional>
#include <string>
#include <vector>

#include "app/lab/real_options.h"
#include "app/live/live_options.h"

namespace app {

struct EmulateOptions {
  std::string experiment;
  std::string bus;
  std::optional<double> drop;
  std::optional<double> delay_ms;
  std::optional<double> garble;
  std::optional<double> silent_after_s;
  std::optional<double> duration_s;
  /// Where to log every frame received and sent, in candump's log format ("" = nowhere).
  std::string can_log;
  std::vector<std::string> sets;
  live::LiveOptions live;
};
int EmulateCommand(const EmulateOptions& options);

using RealOptions = lab::RealOptions;
/// Runs lab::RealRun's steps in order.
int RealCommand(const RealOptions& options);

}  // namespace app
