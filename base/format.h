#pragma once
/// Number formatting shared by config files, error messages and logs: the shortest text that reads
/// back as the same double, and a value of any config field type as one line of text.

#include <array>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

#include "base/demand.h"

namespace base {

/// Shortest text that parses back to exactly `x` (std::to_chars' round-trip form); NaN and the
/// infinities in YAML's spelling (`.nan`, `.inf`, `-.inf`), so the text is also valid YAML.
inline std::string FormatNumber(double x) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  // The longest shortest-form double, -2.2250738585072014e-308, has 24 characters.
  std::array<char, 32> buffer;
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), x);
  GAITLAB_DEMAND(result.ec == std::errc());
  return std::string(buffer.data(), result.ptr);
}

/// `x` with `digits` digits after the point, as printf's `%.*f` writes it: for messages and logs
/// whose numbers line up (a measured 0.123 rad, 12.5 ms).
inline std::string FormatFixed(double x, int digits) {
  // DBL_MAX in fixed notation has 309 digits before the point.
  std::array<char, 512> buffer;
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), x,
                                    std::chars_format::fixed, digits);
  GAITLAB_DEMAND(result.ec == std::errc());
  return std::string(buffer.data(), result.ptr);
}

/// A config field's value for a message: numbers as FormatNumber, strings quoted, lists as
/// `[a, b, c]`.
template <class T>
std::string FormatValue(const T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_integral_v<T>) {
    return std::to_string(value);
  } else if constexpr (std::is_floating_point_v<T>) {
    return FormatNumber(static_cast<double>(value));
  } else if constexpr (std::is_convertible_v<const T&, std::string>) {
    return "'" + std::string(value) + "'";
  } else {
    std::string out = "[";
    bool first = true;
    for (const auto& element : value) {
      out += (first ? "" : ", ") + FormatValue(element);
      first = false;
    }
    return out + "]";
  }
}

}  // namespace base
