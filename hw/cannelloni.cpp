#include "hw/cannelloni.h"

#include "base/demand.h"

namespace hw {
namespace {

void PutBe32(std::vector<uint8_t>* out, uint32_t v) {
  out->push_back(static_cast<uint8_t>(v >> 24));
  out->push_back(static_cast<uint8_t>(v >> 16));
  out->push_back(static_cast<uint8_t>(v >> 8));
  out->push_back(static_cast<uint8_t>(v));
}

uint32_t GetBe32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

// The payload bytes a frame carries on the wire: none for an RTR frame (cannelloni's parser and
// builder both skip the data section then).
int WireDataLen(const CanFrame& frame) {
  return frame.remote() ? 0 : frame.len;
}

}  // namespace

std::vector<uint8_t> EncodeCannelloni(std::span<const CanFrame> frames, uint8_t seq) {
  GAITLAB_DEMAND(frames.size() <= 0xFFFF);
  std::vector<uint8_t> out;
  out.reserve(kCannelloniHeaderSize + frames.size() * (kCannelloniFrameBaseSize + kCanMaxLen));
  out.push_back(kCannelloniVersion);
  out.push_back(kCannelloniOpData);
  out.push_back(seq);
  out.push_back(static_cast<uint8_t>(frames.size() >> 8));
  out.push_back(static_cast<uint8_t>(frames.size()));
  for (const CanFrame& frame : frames) {
    GAITLAB_DEMAND(frame.len <= (frame.fd ? kCanFdMaxLen : kCanMaxLen));
    PutBe32(&out, frame.id);
    out.push_back(frame.fd ? static_cast<uint8_t>(frame.len | kCannelloniFdFlag) : frame.len);
    if (frame.fd) out.push_back(frame.fd_flags);
    const int n = WireDataLen(frame);
    out.insert(out.end(), frame.data.begin(), frame.data.begin() + n);
  }
  return out;
}

bool DecodeCannelloni(std::span<const uint8_t> datagram, CannelloniPacket* packet,
                      std::string* error) {
  GAITLAB_DEMAND(packet != nullptr && error != nullptr);
  const size_t size = datagram.size();
  if (size < static_cast<size_t>(kCannelloniHeaderSize)) {
    *error = "datagram of " + std::to_string(size) + " bytes is shorter than the " +
             std::to_string(kCannelloniHeaderSize) + "-byte header";
    return false;
  }
  const uint8_t* p = datagram.data();
  if (p[0] != kCannelloniVersion) {
    *error = "version " + std::to_string(p[0]) + ", expected " + std::to_string(kCannelloniVersion);
    return false;
  }
  if (p[1] != kCannelloniOpData) {
    *error = "op code " + std::to_string(p[1]) + ", expected DATA (0)";
    return false;
  }
  packet->seq = p[2];
  const int count = (int{p[3]} << 8) | int{p[4]};
  packet->frames.clear();
  packet->frames.reserve(count);
  size_t at = kCannelloniHeaderSize;
  for (int i = 0; i < count; ++i) {
    if (at + kCannelloniFrameBaseSize > size) {
      *error = "frame count " + std::to_string(count) + " but the datagram ends in frame " +
               std::to_string(i);
      return false;
    }
    CanFrame frame;
    frame.id = GetBe32(p + at);
    const uint8_t len_byte = p[at + 4];
    at += kCannelloniFrameBaseSize;
    frame.fd = (len_byte & kCannelloniFdFlag) != 0;
    frame.len = static_cast<uint8_t>(len_byte & ~kCannelloniFdFlag);
    if (frame.len > (frame.fd ? kCanFdMaxLen : kCanMaxLen)) {
      *error = "frame " + std::to_string(i) + " has length " + std::to_string(frame.len);
      return false;
    }
    if (frame.fd) {
      if (at + 1 > size) {
        *error = "frame " + std::to_string(i) + " lacks its CAN FD flags byte";
        return false;
      }
      frame.fd_flags = p[at];
      at += 1;
    }
    const size_t n = static_cast<size_t>(WireDataLen(frame));
    if (at + n > size) {
      *error = "frame " + std::to_string(i) + " claims " + std::to_string(n) +
               " data bytes but the datagram ends first";
      return false;
    }
    std::copy(p + at, p + at + n, frame.data.begin());
    at += n;
    packet->frames.push_back(frame);
  }
  if (at != size) {
    *error =
        std::to_string(size - at) + " bytes left over after " + std::to_string(count) + " frames";
    return false;
  }
  return true;
}

}  // namespace hw
