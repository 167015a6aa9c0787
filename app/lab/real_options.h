#pragma once
/// The command-line options of `gaitlab real` (app/lab/real_run.h), apart so that the command line
/// needs nothing else.

#include <string>
#include <vector>

#include "app/live/live_options.h"

namespace app::lab {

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
