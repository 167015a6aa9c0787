#pragma once
/// The command-line options of `gaitlab real` (app/lab/real_run.h), apart so that the command line
/// needs nothing else.

#include <string>
#include <vector>

#include "app/live/live_options.h"

namespace app::lab {

/// `gaitlab real`'s exit code when the limb stopped because the user asked (STOP on the live page,
/// q on stdin): a normal end. A stop condition, SIGINT or SIGTERM exits 1.
inline constexpr int kExitStoppedOnRequest = 3;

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

}  // namespace app::lab
