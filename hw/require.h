#pragma once
/// Internal to hw: the range check the config structs' Validate methods share.

#include <sstream>
#include <stdexcept>
#include <string>

namespace hw::internal {

/// Throws std::invalid_argument "FIELD = VALUE is out of range: expected ALLOWED" unless `ok`.
template <typename T>
void Require(bool ok, const std::string& field, T value, const std::string& allowed) {
  if (ok) return;
  std::ostringstream msg;
  msg << field << " = " << value << " is out of range: expected " << allowed;
  throw std::invalid_argument(msg.str());
}

}  // namespace hw::internal
