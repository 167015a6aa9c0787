#pragma once
/// cannelloni's UDP datagram format, version 2 (mguentner/cannelloni, doc/udp_format.md,
/// parser.cpp):
///
///     u8 version (2) | u8 op code (0 = DATA) | u8 sequence number | be16 frame count
///     then per frame: be32 can_id (with EFF/RTR/ERR flag bits) | u8 len | [u8 flags] | data
///
/// where bit 0x80 of len marks a CAN FD frame and is followed by its flags byte, and an RTR frame
/// carries no data bytes although len holds its DLC. Everything is big-endian.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hw/can_frame.h"

namespace hw {

inline constexpr uint8_t kCannelloniVersion = 2;
inline constexpr uint8_t kCannelloniOpData = 0;
/// Header bytes (version, op code, sequence number, count) and per-frame base bytes (id, len).
inline constexpr int kCannelloniHeaderSize = 5;
inline constexpr int kCannelloniFrameBaseSize = 5;
/// The len byte's CAN FD marker.
inline constexpr uint8_t kCannelloniFdFlag = 0x80;

/// Encodes `frames` into one datagram with sequence number `seq`. Asserts each frame's length is
/// legal (≤ 8, or ≤ 64 for CAN FD).
std::vector<uint8_t> EncodeCannelloni(std::span<const CanFrame> frames, uint8_t seq);

/// A decoded datagram.
struct CannelloniPacket {
  uint8_t seq = 0;
  std::vector<CanFrame> frames;
};

/// Decodes one datagram. Never trusts it: a wrong version or op code, a count larger than the
/// payload, a length over 8 (64 for CAN FD), or bytes left over after the last frame make the whole
/// datagram invalid. Returns false and says why in `*error`; `*packet` is then unspecified.
bool DecodeCannelloni(std::span<const uint8_t> datagram, CannelloniPacket* packet,
                      std::string* error);

}  // namespace hw
