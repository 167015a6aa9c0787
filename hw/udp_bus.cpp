#include "hw/udp_bus.h"

// UDP transport: CAN frames in cannelloni's datagram format (see cannelloni.h).

#include <algorithm>
#include <cstring>
#include <deque>
#include <stdexcept>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include "base/demand.h"
#include "hw/bus_base.h"
#include "hw/cannelloni.h"
#include "hw/posix_fd.h"

namespace hw {
namespace {

// The largest UDP payload over IPv4; a received datagram never exceeds it.
constexpr size_t kMaxDatagram = 65507;
// Frames per datagram when sending a batch: cannelloni's own default buffer is about 1500 bytes
// (an Ethernet MTU), and 100 classic frames (13 bytes each) fit well inside any MTU-sized read.
constexpr size_t kMaxFramesPerDatagram = 100;
constexpr uint32_t kLoopbackNet = 127;  // 127.0.0.0/8

class UdpBus final : public internal::CanBusBase {
 public:
  UdpBus(uint16_t local_port, const std::string& host, uint16_t remote_port)
      : rx_buffer_(kMaxDatagram) {
    using internal::ErrnoText;
    const std::string numeric_host = host == "localhost" ? "127.0.0.1" : host;
    peer_ = sockaddr_in{};
    peer_.sin_family = AF_INET;
    peer_.sin_port = htons(remote_port);
    if (inet_pton(AF_INET, numeric_host.c_str(), &peer_.sin_addr) != 1) {
      throw std::invalid_argument("udp bus: HOST '" + host +
                                  "' is not a numeric IPv4 address or localhost");
    }
    const bool loopback = (ntohl(peer_.sin_addr.s_addr) >> 24) == kLoopbackNet;

    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) throw std::runtime_error(ErrnoText("udp bus: socket", errno));
    fd_ = std::make_unique<internal::Fd>(fd);
    sockaddr_in local{};
    local.sin_family = AF_INET;
    local.sin_port = htons(local_port);
    local.sin_addr.s_addr = htonl(loopback ? INADDR_LOOPBACK : INADDR_ANY);
    if (::bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof local) < 0) {
      throw std::runtime_error(ErrnoText("udp bus: bind to " +
                                             std::string(loopback ? "127.0.0.1" : "0.0.0.0") + ":" +
                                             std::to_string(local_port),
                                         errno));
    }
    socklen_t len = sizeof local;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len);
    name_ = "udp:" + std::to_string(ntohs(local.sin_port)) + "@" + numeric_host + ":" +
            std::to_string(remote_port);
  }

  bool Send(const CanFrame& frame) override { return SendBatch(std::span(&frame, 1)); }

  bool SendBatch(std::span<const CanFrame> frames) override {
    bool ok = true;
    for (size_t begin = 0; begin < frames.size(); begin += kMaxFramesPerDatagram) {
      const auto chunk =
          frames.subspan(begin, std::min(kMaxFramesPerDatagram, frames.size() - begin));
      const std::vector<uint8_t> datagram = EncodeCannelloni(chunk, seq_++);
      const ssize_t n = ::sendto(fd_->get(), datagram.data(), datagram.size(), 0,
                                 reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_);
      if (n != static_cast<ssize_t>(datagram.size())) {
        last_error_ = n < 0 ? internal::ErrnoText(name_ + ": sendto", errno)
                            : name_ + ": short datagram sent";
        ++counters_.send_failures;
        ok = false;
      } else {
        counters_.frames_sent += chunk.size();
      }
    }
    return ok;
  }

  std::vector<RawWrite> PrepareRawWrites(std::span<const CanFrame> frames) const override {
    // One datagram with every frame, to the peer. Its sequence number is the next one's: the
    // receiver does not check it, and a handler cannot count.
    const std::vector<uint8_t> datagram = EncodeCannelloni(frames, seq_);
    GAITLAB_DEMAND(datagram.size() <= RawWrite::kMaxBytes);
    static_assert(sizeof peer_ <= RawWrite::kMaxAddressBytes);
    RawWrite w;
    w.fd = fd_->get();
    w.len = std::min(datagram.size(), RawWrite::kMaxBytes);
    std::copy_n(datagram.begin(), w.len, w.bytes.begin());
    std::memcpy(w.address.data(), &peer_, sizeof peer_);
    w.address_len = sizeof peer_;
    return {w};
  }

  std::optional<CanFrame> Receive(std::chrono::nanoseconds timeout) override {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point deadline = Clock::now() + timeout;
    while (pending_.empty()) {
      const auto left = deadline - Clock::now();
      const internal::WaitResult wait = internal::WaitReadable(fd_->get(), left);
      if (wait == internal::WaitResult::kTimeout) {
        if (Clock::now() >= deadline) return std::nullopt;
        continue;  // EINTR: wait out the rest
      }
      if (wait == internal::WaitResult::kError) {
        last_error_ = name_ + ": poll failed";
        ++counters_.receive_failures;
        return std::nullopt;
      }
      ReadDatagrams(deadline);
      if (pending_.empty() && Clock::now() >= deadline) return std::nullopt;
    }
    const CanFrame frame = pending_.front();
    pending_.pop_front();
    return Deliver(frame);
  }

 private:
  // Reads the datagrams waiting, each checked, decoded and queued, or counted and dropped, until
  // one brought frames, none is left, or `deadline` passed (one datagram at least): a peer that
  // floods the socket with junk or with huge datagrams cannot hold the caller past its deadline.
  void ReadDatagrams(std::chrono::steady_clock::time_point deadline) {
    for (bool first = true;; first = false) {
      if (!first && (!pending_.empty() || std::chrono::steady_clock::now() >= deadline)) return;
      sockaddr_in from{};
      socklen_t from_len = sizeof from;
      const ssize_t n = ::recvfrom(fd_->get(), rx_buffer_.data(), rx_buffer_.size(), 0,
                                   reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 0) {
        // ECONNREFUSED: an earlier datagram found no listener (ICMP port unreachable); the peer
        // may simply not be up yet, which stale-feedback checks catch.
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != ECONNREFUSED) {
          last_error_ = internal::ErrnoText(name_ + ": recvfrom", errno);
          ++counters_.receive_failures;
        }
        return;
      }
      if (from.sin_family != AF_INET || from.sin_addr.s_addr != peer_.sin_addr.s_addr ||
          from.sin_port != peer_.sin_port) {
        ++counters_.foreign_datagrams;
        continue;
      }
      if (!DecodeCannelloni(std::span(rx_buffer_.data(), static_cast<size_t>(n)), &packet_,
                            &decode_error_)) {
        ++counters_.malformed_datagrams;
        last_error_ = name_ + ": dropped a malformed datagram: " + decode_error_;
        continue;
      }
      pending_.insert(pending_.end(), packet_.frames.begin(), packet_.frames.end());
    }
  }

  std::unique_ptr<internal::Fd> fd_;
  sockaddr_in peer_{};
  uint8_t seq_ = 0;
  std::vector<uint8_t> rx_buffer_;
  CannelloniPacket packet_;
  std::string decode_error_;
  std::deque<CanFrame> pending_;
};

}  // namespace

std::unique_ptr<CanBus> OpenUdpBus(uint16_t local_port, const std::string& host,
                                   uint16_t remote_port) {
  return std::make_unique<UdpBus>(local_port, host, remote_port);
}

}  // namespace hw
