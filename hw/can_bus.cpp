#include "hw/can_bus.h"

#include <array>
#include <charconv>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <stdexcept>

#include <arpa/inet.h>

#include "base/demand.h"
#include "hw/bus_base.h"
#include "hw/can_log.h"
#include "hw/socketcan_bus.h"
#include "hw/udp_bus.h"

namespace hw {
namespace {

// Linux interface names are at most IFNAMSIZ - 1 = 15 characters.
constexpr size_t kMaxInterfaceNameLen = 15;
constexpr const char* kUriForms =
    "expected socketcan:IFNAME (e.g. socketcan:can0) or udp:LOCAL_PORT@HOST:REMOTE_PORT "
    "(e.g. udp:20000@127.0.0.1:20001)";

[[noreturn]] void BadUri(const std::string& uri, const std::string& why) {
  throw std::invalid_argument("bad bus URI '" + uri + "': " + why + "; " + kUriForms);
}

uint16_t ParsePort(const std::string& uri, const std::string& text, const char* which,
                   bool allow_zero) {
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || value > 0xFFFF ||
      (!allow_zero && value == 0)) {
    BadUri(uri, std::string(which) + " '" + text + "' is not a port number in [" +
                    (allow_zero ? "0" : "1") + ", 65535]");
  }
  return static_cast<uint16_t>(value);
}

// The two endpoints of an in-process bus share one queue per direction.
struct MemoryWire {
  std::mutex mutex;
  std::condition_variable ready[2];
  std::deque<CanFrame> queue[2];  // queue[i]: frames waiting for endpoint i
};

class MemoryBus final : public internal::CanBusBase {
 public:
  MemoryBus(std::shared_ptr<MemoryWire> wire, int side)
      : CanBusBase("memory:" + std::to_string(side)), wire_(std::move(wire)), side_(side) {}

  bool Send(const CanFrame& frame) override {
    {
      std::lock_guard lock(wire_->mutex);
      wire_->queue[1 - side_].push_back(frame);
    }
    wire_->ready[1 - side_].notify_one();
    ++counters_.frames_sent;
    return true;
  }

  std::optional<CanFrame> Receive(std::chrono::nanoseconds timeout) override {
    std::unique_lock lock(wire_->mutex);
    auto& queue = wire_->queue[side_];
    if (!wire_->ready[side_].wait_for(lock, timeout, [&] { return !queue.empty(); })) {
      return std::nullopt;
    }
    const CanFrame frame = queue.front();
    queue.pop_front();
    return Deliver(frame);
  }

 private:
  std::shared_ptr<MemoryWire> wire_;
  int side_;
};

}  // namespace

const char* ToString(BusState state) {
  static constexpr std::array<const char*, 3> kNames{"error-active", "error-passive", "bus-off"};
  return kNames[static_cast<std::size_t>(state)];
}

BusState NextBusState(BusState current, const CanFrame& error_frame) {
  GAITLAB_DEMAND(error_frame.error());
  if (error_frame.id & kCanErrBusOff) return BusState::kBusOff;
  if ((error_frame.id & kCanErrCrtl) && error_frame.len > 1 &&
      (error_frame.data[1] & (kCanErrCrtlRxPassive | kCanErrCrtlTxPassive))) {
    return BusState::kErrorPassive;
  }
  if (error_frame.id & kCanErrRestarted) return BusState::kErrorActive;
  return current;
}

bool CanBus::SendBatch(std::span<const CanFrame> frames) {
  bool ok = true;
  for (const CanFrame& frame : frames) ok = Send(frame) && ok;
  return ok;
}

BusUri ParseBusUri(const std::string& uri) {
  BusUri out;
  const size_t colon = uri.find(':');
  if (colon == std::string::npos) BadUri(uri, "no transport prefix");
  const std::string scheme = uri.substr(0, colon);
  const std::string rest = uri.substr(colon + 1);
  if (scheme == "socketcan") {
    out.kind = BusUri::Kind::kSocketCan;
    if (rest.empty() || rest.size() > kMaxInterfaceNameLen ||
        rest.find_first_of("/: \t") != std::string::npos) {
      BadUri(uri, "'" + rest + "' is not an interface name (1 to 15 characters, no '/', ':')");
    }
    out.interface_name = rest;
    return out;
  }
  if (scheme != "udp") BadUri(uri, "unknown transport '" + scheme + "'");
  out.kind = BusUri::Kind::kUdp;
  const size_t at = rest.find('@');
  const size_t port_colon = rest.rfind(':');
  if (at == std::string::npos || port_colon == std::string::npos || port_colon < at) {
    BadUri(uri, "the udp form needs LOCAL_PORT@HOST:REMOTE_PORT");
  }
  out.local_port = ParsePort(uri, rest.substr(0, at), "LOCAL_PORT", /*allow_zero=*/true);
  out.host = rest.substr(at + 1, port_colon - at - 1);
  out.remote_port = ParsePort(uri, rest.substr(port_colon + 1), "REMOTE_PORT", false);
  in_addr addr{};
  if (out.host != "localhost" && inet_pton(AF_INET, out.host.c_str(), &addr) != 1) {
    BadUri(uri, "HOST '" + out.host + "' is not a numeric IPv4 address or localhost");
  }
  return out;
}

std::unique_ptr<CanBus> OpenBus(const std::string& uri) {
  const BusUri parsed = ParseBusUri(uri);
  if (parsed.kind == BusUri::Kind::kSocketCan) return OpenSocketCanBus(parsed.interface_name);
  return OpenUdpBus(parsed.local_port, parsed.host, parsed.remote_port);
}

std::pair<std::unique_ptr<CanBus>, std::unique_ptr<CanBus>> MakeMemoryBusPair() {
  auto wire = std::make_shared<MemoryWire>();
  return {std::make_unique<MemoryBus>(wire, 0), std::make_unique<MemoryBus>(wire, 1)};
}

std::vector<RawWrite> CanBus::PrepareRawWrites(std::span<const CanFrame>) const {
  return {};
}

LoggingBus::LoggingBus(std::unique_ptr<CanBus> inner, CanLog& log, bool log_received)
    : inner_(std::move(inner)), log_(log), log_received_(log_received) {
  GAITLAB_DEMAND(inner_ != nullptr);
}

bool LoggingBus::Send(const CanFrame& frame) {
  return SendBatch(std::span(&frame, 1));
}

bool LoggingBus::SendBatch(std::span<const CanFrame> frames) {
  const bool sent = inner_->SendBatch(frames);
  if (sent) log_.Write(frames);
  return sent;
}

std::optional<CanFrame> LoggingBus::Receive(std::chrono::nanoseconds timeout) {
  std::optional<CanFrame> frame = inner_->Receive(timeout);
  if (frame && log_received_) log_.Write(std::span(&*frame, 1));
  return frame;
}

std::vector<RawWrite> LoggingBus::PrepareRawWrites(std::span<const CanFrame> frames) const {
  std::vector<RawWrite> writes = inner_->PrepareRawWrites(frames);
  const std::vector<RawWrite> lines = log_.PrepareLineWrites(frames);
  writes.insert(writes.end(), lines.begin(), lines.end());
  return writes;
}

}  // namespace hw
