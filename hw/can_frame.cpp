#include "hw/can_frame.h"

#include <cassert>
#include <cstdio>
#include <cstring>

namespace hw {

bool CanFrame::operator==(const CanFrame& other) const {
  if (id != other.id || len != other.len || fd != other.fd) return false;
  if (fd && fd_flags != other.fd_flags) return false;
  // An RTR frame's len is a requested DLC: it carries no payload to compare.
  if (remote()) return true;
  return std::memcmp(data.data(), other.data.data(), len) == 0;
}

CanFrame MakeFrame(uint32_t can_id, std::initializer_list<uint8_t> bytes, bool extended) {
  assert(bytes.size() <= static_cast<size_t>(kCanMaxLen));
  CanFrame frame;
  frame.id = extended ? ((can_id & kCanEffMask) | kCanEffFlag) : (can_id & kCanSffMask);
  frame.len = static_cast<uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), frame.data.begin());
  return frame;
}

std::string FormatCandump(const std::string& interface_name, const CanFrame& frame) {
  // Layout of can-utils' candump (lib.c): ids padded to 3 or 8 hex digits, the length in
  // brackets (two digits for CAN FD), then the bytes in upper-case hex.
  char id_text[16];
  if (frame.error()) {
    std::snprintf(id_text, sizeof id_text, "%08X", frame.id & (kCanEffMask | kCanErrFlag));
  } else if (frame.extended()) {
    std::snprintf(id_text, sizeof id_text, "%08X", frame.can_id());
  } else {
    std::snprintf(id_text, sizeof id_text, "%03X", frame.can_id());
  }
  char len_text[16];
  if (frame.fd) {
    std::snprintf(len_text, sizeof len_text, "  [%02d]", frame.len);
  } else {
    std::snprintf(len_text, sizeof len_text, "   [%d]", frame.len);
  }
  std::string line = interface_name + "  " + id_text + len_text;
  if (frame.remote()) return line + "  remote request";
  line += " ";
  for (int i = 0; i < frame.len; ++i) {
    char byte_text[4];
    std::snprintf(byte_text, sizeof byte_text, " %02X", frame.data[i]);
    line += byte_text;
  }
  return line;
}

std::string DescribeErrorFrame(const CanFrame& frame) {
  assert(frame.error());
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
