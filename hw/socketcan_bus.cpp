#include "hw/socketcan_bus.h"

// SocketCAN transport: a raw PF_CAN socket bound to one interface.

#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include "base/demand.h"
#include "hw/bus_base.h"
#include "hw/posix_fd.h"

namespace hw {
namespace {

// hw::CanFrame carries the kernel's flag and error-class values so ids pass through unchanged.
static_assert(kCanEffFlag == CAN_EFF_FLAG && kCanRtrFlag == CAN_RTR_FLAG &&
              kCanErrFlag == CAN_ERR_FLAG && kCanSffMask == CAN_SFF_MASK &&
              kCanEffMask == CAN_EFF_MASK);
static_assert(kCanErrTxTimeout == CAN_ERR_TX_TIMEOUT && kCanErrLostArb == CAN_ERR_LOSTARB &&
              kCanErrCrtl == CAN_ERR_CRTL && kCanErrProt == CAN_ERR_PROT &&
              kCanErrTrx == CAN_ERR_TRX && kCanErrAck == CAN_ERR_ACK &&
              kCanErrBusOff == CAN_ERR_BUSOFF && kCanErrBusError == CAN_ERR_BUSERROR &&
              kCanErrRestarted == CAN_ERR_RESTARTED);
static_assert(kCanErrCrtlRxPassive == CAN_ERR_CRTL_RX_PASSIVE &&
              kCanErrCrtlTxPassive == CAN_ERR_CRTL_TX_PASSIVE);
static_assert(kCanMaxLen == CAN_MAX_DLEN);

can_frame ToRaw(const CanFrame& frame) {
  GAITLAB_DEMAND(!frame.fd && frame.len <= CAN_MAX_DLEN);
  can_frame raw{};
  raw.can_id = frame.id;
  raw.len = frame.len;
  std::copy(frame.data.begin(), frame.data.begin() + frame.len, raw.data);
  return raw;
}

class SocketCanBus final : public internal::CanBusBase {
 public:
  explicit SocketCanBus(const std::string& interface_name)
      : CanBusBase("socketcan:" + interface_name) {
    using internal::ErrnoText;
    const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
      const int err = errno;
      if (err == EAFNOSUPPORT) {
        throw std::runtime_error(
            "socketcan:" + interface_name +
            ": this kernel has no CAN support (socket(PF_CAN) failed: address family not "
            "supported); load the can and can_raw modules, or use the udp: transport "
            "(udp:LOCAL_PORT@HOST:REMOTE_PORT, cannelloni's UDP format) instead");
      }
      throw std::runtime_error(ErrnoText("socketcan:" + interface_name + ": socket(PF_CAN)", err));
    }
    fd_ = std::make_unique<internal::Fd>(fd);

    ifreq ifr{};
    GAITLAB_DEMAND(interface_name.size() < sizeof ifr.ifr_name);
    std::copy(interface_name.begin(), interface_name.end(), ifr.ifr_name);
    if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
      throw std::runtime_error(ErrnoText(
          "socketcan:" + interface_name + ": no such CAN interface (SIOCGIFINDEX)", errno));
    }
    // Every error class: the limb must stop on any of them, so none may be filtered out.
    const can_err_mask_t err_mask = CAN_ERR_MASK;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
      throw std::runtime_error(
          ErrnoText("socketcan:" + interface_name + ": setsockopt(CAN_RAW_ERR_FILTER)", errno));
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
      throw std::runtime_error(ErrnoText("socketcan:" + interface_name + ": bind", errno));
    }
  }

  bool Send(const CanFrame& frame) override {
    const can_frame raw = ToRaw(frame);
    const ssize_t n = ::write(fd_->get(), &raw, sizeof raw);
    if (n != static_cast<ssize_t>(sizeof raw)) {
      last_error_ = n < 0 ? internal::ErrnoText(name_ + ": write", errno)
                          : name_ + ": short write of a CAN frame";
      ++counters_.send_failures;
      return false;
    }
    ++counters_.frames_sent;
    return true;
  }

  std::vector<RawWrite> PrepareRawWrites(std::span<const CanFrame> frames) const override {
    std::vector<RawWrite> writes;
    for (const CanFrame& frame : frames) {
      const can_frame raw = ToRaw(frame);
      static_assert(sizeof raw <= RawWrite::kMaxBytes);
      RawWrite w;
      w.fd = fd_->get();
      w.len = sizeof raw;
      std::memcpy(w.bytes.data(), &raw, sizeof raw);
      writes.push_back(w);
    }
    return writes;
  }

  std::optional<CanFrame> Receive(std::chrono::nanoseconds timeout) override {
    const internal::WaitResult wait = internal::WaitReadable(fd_->get(), timeout);
    if (wait == internal::WaitResult::kTimeout) return std::nullopt;
    can_frame raw{};
    const ssize_t n =
        wait == internal::WaitResult::kReadable ? ::read(fd_->get(), &raw, sizeof raw) : -1;
    if (n != static_cast<ssize_t>(sizeof raw)) {
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return std::nullopt;
      last_error_ = n < 0 ? internal::ErrnoText(name_ + ": read", errno)
                          : name_ + ": short read of a CAN frame";
      ++counters_.receive_failures;
      return std::nullopt;
    }
    CanFrame frame;
    frame.id = raw.can_id;
    frame.len = std::min<uint8_t>(raw.len, CAN_MAX_DLEN);
    std::copy(raw.data, raw.data + frame.len, frame.data.begin());
    return Deliver(frame);
  }

 private:
  std::unique_ptr<internal::Fd> fd_;
};

}  // namespace

std::unique_ptr<CanBus> OpenSocketCanBus(const std::string& interface_name) {
  return std::make_unique<SocketCanBus>(interface_name);
}

}  // namespace hw
