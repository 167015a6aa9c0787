#pragma once
// Test helper: reads candump log files (`(1734250000.123456) can0 001#FFFFFFFFFFFFFFFC`) by the
// rules of python-can's CanutilsLogReader (can/io/canutils.py, python3-can 4.1 in Debian 12), so
// that a line this parser takes is a line python-can takes: exactly three fields; the stamp in
// parentheses; `ID#DATA` with an id of more than 3 hex digits extended; `R` and an optional DLC for
// RTR; `##` and a flags digit for CAN FD; an error frame when the id has CAN_ERR_FLAG.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "hw/can_frame.h"

namespace hw::testing {

struct CandumpLine {
  double time_s = 0.0;
  std::string interface_name;
  CanFrame frame;
  std::optional<FrameDirection> direction;  ///< the ` R` / ` T` flag, when the line has one
};

inline bool IsHex(const std::string& text) {
  return !text.empty() && text.find_first_not_of("0123456789abcdefABCDEF") == std::string::npos;
}

/// One line, or nullopt if python-can would refuse it.
inline std::optional<CandumpLine> ParseCandumpLine(const std::string& line) {
  std::istringstream in(line);
  std::string stamp, interface_name, body, flag, extra;
  if (!(in >> stamp >> interface_name >> body) || ((in >> flag) && (in >> extra))) {
    return std::nullopt;
  }
  // python-can reads a last field of R or T (either case) as the direction, and refuses others.
  std::optional<FrameDirection> direction;
  if (!flag.empty()) {
    if (flag == "R" || flag == "r") {
      direction = FrameDirection::kReceived;
    } else if (flag == "T" || flag == "t") {
      direction = FrameDirection::kSent;
    } else {
      return std::nullopt;
    }
  }
  if (stamp.size() < 3 || stamp.front() != '(' || stamp.back() != ')') return std::nullopt;
  CandumpLine out;
  try {
    std::size_t used = 0;
    out.time_s = std::stod(stamp.substr(1, stamp.size() - 2), &used);
    if (used != stamp.size() - 2) return std::nullopt;
  } catch (const std::exception&) {
    return std::nullopt;
  }
  out.interface_name = interface_name;
  out.direction = direction;
  const std::size_t hash = body.find('#');
  if (hash == std::string::npos) return std::nullopt;
  const std::string id_text = body.substr(0, hash);
  std::string data = body.substr(hash + 1);
  if (!IsHex(id_text) || id_text.size() > 8) return std::nullopt;
  const uint32_t id = static_cast<uint32_t>(std::stoul(id_text, nullptr, 16));
  CanFrame& f = out.frame;
  if (id & kCanErrFlag) {
    f.id = id & (kCanEffMask | kCanErrFlag);
  } else if (id_text.size() > 3) {
    f.id = (id & kCanEffMask) | kCanEffFlag;
  } else {
    f.id = id & kCanSffMask;
  }
  if (!data.empty() && data[0] == '#') {
    if (data.size() < 2 || !IsHex(data.substr(1, 1))) return std::nullopt;
    f.fd = true;
    f.fd_flags = static_cast<uint8_t>(std::stoul(data.substr(1, 1), nullptr, 16));
    data = data.substr(2);
  }
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    f.id |= kCanRtrFlag;
    if (data.size() > 1) {
      if (data.size() != 2 || data[1] < '0' || data[1] > '8') return std::nullopt;
      f.len = static_cast<uint8_t>(data[1] - '0');
    }
    return out;
  }
  if (data.size() % 2 != 0 || (!data.empty() && !IsHex(data))) return std::nullopt;
  if (data.size() / 2 > static_cast<std::size_t>(f.fd ? kCanFdMaxLen : kCanMaxLen)) {
    return std::nullopt;
  }
  f.len = static_cast<uint8_t>(data.size() / 2);
  for (std::size_t i = 0; i < f.len; ++i) {
    f.data[i] = static_cast<uint8_t>(std::stoul(data.substr(2 * i, 2), nullptr, 16));
  }
  return out;
}

/// The lines of a candump log file, those python-can would refuse apart.
struct CandumpFile {
  std::vector<CandumpLine> lines;
  std::vector<std::string> bad;  ///< "LINE: text" of each line python-can would refuse
};

inline CandumpFile ReadCandumpFile(const std::filesystem::path& path) {
  CandumpFile file;
  std::ifstream in(path);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;  // python-can skips empty lines
    if (auto parsed = ParseCandumpLine(line)) {
      file.lines.push_back(*parsed);
    } else {
      file.bad.push_back(std::to_string(number) + ": " + line);
    }
  }
  return file;
}

}  // namespace hw::testing
