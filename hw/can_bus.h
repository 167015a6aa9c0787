#pragma once
/// CAN transports (docs/design.md §8): a raw SocketCAN socket, CAN frames in cannelloni's UDP
/// format, an in-process pair for tests and dry runs, and a decorator that logs the frames passing
/// through.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hw/can_frame.h"
#include "hw/emergency_stop.h"

namespace hw {

/// The controller's view of the bus. Error-active is normal; error-passive means many errors were
/// seen; bus-off means the controller stopped taking part in traffic.
enum class BusState { kErrorActive, kErrorPassive, kBusOff };

const char* ToString(BusState state);

/// The bus state after `error_frame` (asserted to be an error frame): bus-off on kCanErrBusOff,
/// error-passive on a controller rx/tx-passive report, error-active again on kCanErrRestarted.
BusState NextBusState(BusState current, const CanFrame& error_frame);

/// What a bus has seen since it was opened. Counters only grow.
struct BusCounters {
  uint64_t frames_sent = 0;          ///< frames handed to the transport successfully
  uint64_t frames_received = 0;      ///< frames delivered by Receive (error frames included)
  uint64_t send_failures = 0;        ///< Send/SendBatch calls that failed (frames counted once)
  uint64_t error_frames = 0;         ///< error frames received
  uint64_t malformed_datagrams = 0;  ///< UDP: datagrams that failed to decode, dropped
  uint64_t foreign_datagrams = 0;    ///< UDP: datagrams from a sender other than HOST:PORT, dropped
  uint64_t receive_failures = 0;     ///< reads that failed at the socket
};

/// A CAN bus endpoint. Not thread-safe: one thread uses one endpoint.
class CanBus {
 public:
  virtual ~CanBus() = default;

  /// Sends one frame. Returns false (and counts a send failure, see last_error()) when the
  /// transport refused it; never throws.
  virtual bool Send(const CanFrame& frame) = 0;
  /// Sends several frames, in one datagram where the transport allows it. Returns false if any
  /// frame was refused.
  virtual bool SendBatch(std::span<const CanFrame> frames);
  /// Waits up to `timeout` for a frame. Error frames are delivered too (frame.error() is true) and
  /// update state(). Returns nullopt on timeout; malformed or foreign input is counted and dropped.
  virtual std::optional<CanFrame> Receive(std::chrono::nanoseconds timeout) = 0;
  virtual BusState state() const = 0;
  virtual const BusCounters& counters() const = 0;
  /// The most recent transport error in words ("" if none).
  virtual const std::string& last_error() const = 0;
  /// The bus URI, for messages (`udp:20000@127.0.0.1:20001`, `socketcan:can0`).
  virtual const std::string& name() const = 0;
  /// `frames` encoded for this transport's descriptor, to be written later by the emergency stop
  /// (hw/emergency_stop.h) from a signal handler. Empty where the transport has no descriptor (the
  /// in-memory pair). A handful of classic frames at most (they must fit RawWrite::kMaxBytes).
  virtual std::vector<RawWrite> PrepareRawWrites(std::span<const CanFrame> frames) const;
};

/// A parsed bus URI.
struct BusUri {
  enum class Kind { kSocketCan, kUdp };
  Kind kind = Kind::kUdp;
  std::string interface_name;  ///< socketcan: the interface, e.g. `can0`
  uint16_t local_port = 0;     ///< udp: port bound locally (0 = any free port)
  std::string host;            ///< udp: the peer's numeric IPv4 address (`localhost` = 127.0.0.1)
  uint16_t remote_port = 0;    ///< udp: the peer's port
};

/// Parses `socketcan:IFNAME` or `udp:LOCAL_PORT@HOST:REMOTE_PORT`.
/// @throws std::invalid_argument naming the URI and the two accepted forms.
BusUri ParseBusUri(const std::string& uri);

/// Opens the bus a URI names (see ParseBusUri).
/// @throws std::invalid_argument for a bad URI; std::runtime_error when the transport cannot be
///   opened (no CAN in the kernel: the message says so and names the udp: transport; a port in
///   use).
std::unique_ptr<CanBus> OpenBus(const std::string& uri);

/// Two in-process endpoints joined back to back: what one sends, the other receives. Each endpoint
/// may live in its own thread. For tests, and for dry runs against an emulated limb.
std::pair<std::unique_ptr<CanBus>, std::unique_ptr<CanBus>> MakeMemoryBusPair();

class CanLog;

/// A decorator that logs every frame sent through it and, when `log_received`, every frame
/// received, to a CanLog (candump's log format). A frame is logged once the inner bus took it.
///
/// A dry run of the real limb cannot read a limb, so it runs the policy against an emulated one:
/// `CanLimb` on a `LoggingBus` to standard output over one end of `MakeMemoryBusPair()`, a
/// `MotorEmulator` on a simulated limb at the other end; `hw::DryRunBus` (motor_emulator.h)
/// packages exactly that.
class LoggingBus final : public CanBus {
 public:
  /// `log` must outlive the bus.
  LoggingBus(std::unique_ptr<CanBus> inner, CanLog& log, bool log_received = true);

  bool Send(const CanFrame& frame) override;
  bool SendBatch(std::span<const CanFrame> frames) override;
  std::optional<CanFrame> Receive(std::chrono::nanoseconds timeout) override;
  BusState state() const override { return inner_->state(); }
  const BusCounters& counters() const override { return inner_->counters(); }
  const std::string& last_error() const override { return inner_->last_error(); }
  const std::string& name() const override { return inner_->name(); }
  /// The inner bus's writes, then a log line per frame.
  std::vector<RawWrite> PrepareRawWrites(std::span<const CanFrame> frames) const override;

 private:
  std::unique_ptr<CanBus> inner_;
  CanLog& log_;
  bool log_received_;
};

}  // namespace hw
