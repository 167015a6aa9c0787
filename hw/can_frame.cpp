#include "hw/can_frame.h"

#include <cstdio>
#include <cstring>

#include "base/demand.h"

namespace hw {

bool CanFrame::operator==(const CanFrame& other) const {
  if (id != other.id || len != other.len || fd != other.fd) return false;
  if (fd && fd_flags != other.fd_flags) return false;
  // An RTR frame's len is a requested DLC: it carries no payload to compare.
  if (remote()) return true;
  return std::memcmp(data.data(), other.data.data(), len) == 0;
}

CanFrame MakeFrame(uint32_t can_id, std::initializer_list<uint8_t> bytes, bool extended) {
  GAITLAB_DEMAND(bytes.size() <= static_cast<size_t>(kCanMaxLen));
  CanFrame frame;
  frame.id = extended ? ((can_id & kCanEffMask) | kCanEffFlag) : (can_id & kCanSffMask);
  frame.len = static_cast<uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), frame.data.begin());
  return frame;
}

void WriteCandumpStamp(std::int64_t unix_time_us, char* out) {
  constexpr std::int64_t kUsPerS = 1'000'000;
  constexpr int kSecondDigits = 10;
  constexpr int kMicroDigits = 6;
  std::int64_t seconds = unix_time_us / kUsPerS;
  std::int64_t micros = unix_time_us % kUsPerS;
  for (int i = kSecondDigits - 1; i >= 0; --i, seconds /= 10) out[i] = char('0' + seconds % 10);
  out[kSecondDigits] = '.';
  for (int i = kMicroDigits - 1; i >= 0; --i, micros /= 10) {
    out[kSecondDigits + 1 + i] = char('0' + micros % 10);
  }
}

std::string FormatCandumpLog(std::int64_t unix_time_us, std::string_view interface_name,
                             const CanFrame& frame) {
  char stamp[kCandumpStampLen];
  WriteCandumpStamp(unix_time_us, stamp);
  std::string line = "(";
  line.append(stamp, kCandumpStampLen);
  line += ") ";
  line += interface_name;
  line += ' ';
  char text[16];
  if (frame.error()) {
    std::snprintf(text, sizeof text, "%08X#", frame.id & (kCanEffMask | kCanErrFlag));
  } else if (frame.extended()) {
    std::snprintf(text, sizeof text, "%08X#", frame.can_id());
  } else {
    std::snprintf(text, sizeof text, "%03X#", frame.can_id());
  }
  line += text;
  // CAN FD has no RTR bit.
  if (frame.remote() && !frame.fd) {
    line += 'R';
    if (frame.len > 0 && frame.len <= kCanMaxLen) line += char('0' + frame.len);
    return line;
  }
  if (frame.fd) {
    std::snprintf(text, sizeof text, "#%X", frame.fd_flags & 0xF);
    line += text;
  }
  for (int i = 0; i < frame.len; ++i) {
    std::snprintf(text, sizeof text, "%02X", frame.data[i]);
    line += text;
  }
  return line;
}

std::string DescribeErrorFrame(const CanFrame& frame) {
  GAITLAB_DEMAND(frame.error());
  struct Class {
    uint32_t bit;
    const char* what;
  };
  static constexpr Class kClasses[] = {
      {kCanErrTxTimeout, "tx timeout"}, {kCanErrLostArb, "lost arbitration"},
      {kCanErrCrtl, "controller"},      {kCanErrProt, "protocol violation"},
      {kCanErrTrx, "transceiver"},      {kCanErrAck, "no ack"},
      {kCanErrBusOff, "bus-off"},       {kCanErrBusError, "bus error"},
      {kCanErrRestarted, "restarted"},
  };
  std::string text;
  for (const Class& c : kClasses) {
    if ((frame.id & c.bit) == 0) continue;
    if (!text.empty()) text += "; ";
    text += c.what;
    if (c.bit == kCanErrCrtl && frame.len > 1) {
      if (frame.data[1] & kCanErrCrtlRxPassive) text += ": rx error passive";
      if (frame.data[1] & kCanErrCrtlTxPassive) text += ": tx error passive";
    }
  }
  if (text.empty()) text = "unclassified error frame";
  return text;
}

}  // namespace hw
