#pragma once
/// The user's mistakes that are not in an experiment file (exit code 2 in app/main.cpp, ValueError
/// in Python): a flag, a run folder, a policy that does not fit.

#include <stdexcept>

namespace app::lab {

/// A bad flag, a missing run folder, a file that is not what the command needs.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace app::lab
