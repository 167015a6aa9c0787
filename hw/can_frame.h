#pragma once
/// A CAN frame as gaitlab sees it, independent of the kernel's `struct can_frame` (which stays
/// inside hw's .cpp files), and candump's log format for frame logs and dry runs.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace hw {

/// Flag bits carried in CanFrame::id, with the values of <linux/can.h> (CAN_EFF_FLAG, CAN_RTR_FLAG,
/// CAN_ERR_FLAG) so ids cross the kernel and cannelloni boundaries unchanged.
inline constexpr uint32_t kCanEffFlag = 0x80000000U;  ///< extended (29-bit) identifier
inline constexpr uint32_t kCanRtrFlag = 0x40000000U;  ///< remote transmission request
inline constexpr uint32_t kCanErrFlag = 0x20000000U;  ///< error frame (from the controller)
inline constexpr uint32_t kCanSffMask = 0x000007FFU;  ///< standard (11-bit) identifier bits
inline constexpr uint32_t kCanEffMask = 0x1FFFFFFFU;  ///< extended (29-bit) identifier bits

/// Error classes in an error frame's id (<linux/can/error.h> values).
inline constexpr uint32_t kCanErrTxTimeout = 0x00000001U;  ///< TX timeout (by netdevice driver)
inline constexpr uint32_t kCanErrLostArb = 0x00000002U;    ///< lost arbitration
inline constexpr uint32_t kCanErrCrtl = 0x00000004U;       ///< controller problems (data[1])
inline constexpr uint32_t kCanErrProt = 0x00000008U;       ///< protocol violations
inline constexpr uint32_t kCanErrTrx = 0x00000010U;        ///< transceiver status
inline constexpr uint32_t kCanErrAck = 0x00000020U;        ///< no acknowledge on transmission
inline constexpr uint32_t kCanErrBusOff = 0x00000040U;     ///< bus off
inline constexpr uint32_t kCanErrBusError = 0x00000080U;   ///< bus error
inline constexpr uint32_t kCanErrRestarted = 0x00000100U;  ///< controller restarted
/// Controller problem details in data[1] of a kCanErrCrtl frame.
inline constexpr uint8_t kCanErrCrtlRxPassive = 0x10;  ///< reached error passive status RX
inline constexpr uint8_t kCanErrCrtlTxPassive = 0x20;  ///< reached error passive status TX

/// Largest payload of a classic CAN frame and of a CAN FD frame, bytes.
inline constexpr int kCanMaxLen = 8;
inline constexpr int kCanFdMaxLen = 64;

/// One CAN (or CAN FD) frame. `id` holds the identifier and the flag bits above.
struct CanFrame {
  uint32_t id = 0;       ///< identifier plus kCanEffFlag / kCanRtrFlag / kCanErrFlag
  uint8_t len = 0;       ///< payload length (for RTR frames: the requested DLC), bytes
  bool fd = false;       ///< a CAN FD frame (payload up to 64 bytes)
  uint8_t fd_flags = 0;  ///< CAN FD flags (BRS, ESI), meaningful only when fd
  std::array<uint8_t, kCanFdMaxLen> data{};  ///< payload; bytes past len are zero

  /// The identifier without flag bits.
  uint32_t can_id() const { return id & ((id & kCanEffFlag) ? kCanEffMask : kCanSffMask); }
  bool extended() const { return (id & kCanEffFlag) != 0; }
  bool remote() const { return (id & kCanRtrFlag) != 0; }
  bool error() const { return (id & kCanErrFlag) != 0; }

  bool operator==(const CanFrame& other) const;
};

/// Makes a classic data frame with a standard or (extended = true) extended identifier.
/// `bytes` must hold at most 8 bytes (asserted).
CanFrame MakeFrame(uint32_t can_id, std::initializer_list<uint8_t> bytes, bool extended = false);

/// The time stamp of a candump log line, `(SSSSSSSSSS.UUUUUU)`: its offset in the line and its
/// length without the parentheses (ten digits of seconds since the epoch, six of microseconds).
inline constexpr int kCandumpStampOffset = 1;
inline constexpr int kCandumpStampLen = 17;

/// Writes `unix_time_us` (microseconds since the epoch, ≥ 0) as the kCandumpStampLen characters
/// `SSSSSSSSSS.UUUUUU` at `out`, no terminator. Async-signal-safe: no allocation, no locale.
void WriteCandumpStamp(std::int64_t unix_time_us, char* out);

/// Which way a logged frame went, seen from the process that logs it: candump's `R` (received) and
/// `T` (transmitted) flag at the end of a log line, which python-can's CanutilsLogReader reads as
/// Message.is_rx.
enum class FrameDirection { kReceived, kSent };

/// Formats a frame as one line of candump's log format (what `candump -l` writes, `canplayer`
/// replays and python-can's CanutilsLogReader reads), without the newline, e.g.
/// `(1734250000.123456) can0 001#FFFFFFFFFFFFFFFC`. As can-utils' lib.c: standard ids as 3 hex
/// digits, extended ids as 8, error frames as 8 digits of the id with CAN_ERR_FLAG; an RTR frame as
/// `R` plus its DLC when not zero; CAN FD as `##` and the flags nibble before the data. With a
/// `direction`, the line ends in ` R` or ` T` (`... 001#FFFFFFFFFFFFFFFC T`).
std::string FormatCandumpLog(std::int64_t unix_time_us, std::string_view interface_name,
                             const CanFrame& frame,
                             std::optional<FrameDirection> direction = std::nullopt);

/// A one-line description of an error frame's classes, e.g. "bus-off; controller: tx error
/// passive". Asserts frame.error().
std::string DescribeErrorFrame(const CanFrame& frame);

}  // namespace hw
