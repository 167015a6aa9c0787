#pragma once
/// `gaitlab emulate` and `gaitlab real` (docs/design.md §8): the simulated limb behind the motor
/// protocol, and a trained policy on a limb over CAN.

#include <optional>
#include <string>
#include <vector>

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

struct RealOptions {
  std::string run_dir;
  std::string bus;
  bool dry_run = false;
  bool step = false;
  int cycles = 1;
  std::string out_dir;
  std::vector<std::string> sets;
  live::LiveOptions live;
};
int RealCommand(const RealOptions& options);

}  // namespace app
