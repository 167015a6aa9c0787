#pragma once
/// The last resort of a process whose motors are in motor mode (docs/design.md §8): stop frames
/// prepared in advance and sent from a fatal-signal handler, from std::terminate or from exit(), so
/// that a crash still leaves every motor with zero velocity and then out of motor mode wherever the
/// process can still run at all. Once armed nothing here allocates, locks or formats: a handler
/// only calls write(2), sendto(2), clock_gettime(2) and nanosleep(2) on bytes packed beforehand.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace hw {

/// One write(2), or sendto(2) when it has an address, prepared in advance: a transport's encoded
/// frames (CanBus::PrepareRawWrites) or a line of the frame log (CanLog::PrepareLineWrites).
struct RawWrite {
  static constexpr std::size_t kMaxBytes = 96;
  static constexpr std::size_t kMaxAddressBytes = 16;  ///< a sockaddr_in

  int fd = -1;
  std::array<std::uint8_t, kMaxBytes> bytes{};
  std::size_t len = 0;
  std::array<std::uint8_t, kMaxAddressBytes> address{};  ///< sendto's destination
  std::uint32_t address_len = 0;                         ///< 0: write(2)
  /// Where the current time goes as candump's log stamp (kCandumpStampLen bytes), or −1.
  int stamp_offset = -1;
};

/// The most writes of one stage (zero velocity, or exit motor mode).
inline constexpr std::size_t kMaxEmergencyWrites = 8;

/// Installs, once per process, what fires an armed emergency stop: std::set_terminate, handlers of
/// the fatal signals (SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGTRAP, SIGSYS, SIGQUIT, SIGXCPU)
/// and an atexit hook. Each lets the process end as it would have after the stop: the signal's
/// default action (a core dump included), the previous terminate handler. SIGPIPE and SIGXFSZ are
/// ignored from then on, so that a write to a closed pipe or past a file size limit fails with an
/// error instead of killing the process with its motors on.
void InstallCrashHandlers();

/// Arms the stop of `owner` (a limb entering motor mode): `zero_velocity` is written, then after
/// `hold_s` `exit_motor_mode`. The writes are copied (at most kMaxEmergencyWrites each, asserted);
/// arming again replaces the stop armed before.
void ArmEmergencyStop(const void* owner, std::span<const RawWrite> zero_velocity, double hold_s,
                      std::span<const RawWrite> exit_motor_mode);
/// Disarms the stop of `owner` (its orderly stop is done); another owner's stop stays armed.
void DisarmEmergencyStop(const void* owner);
/// Whether a stop is armed, that is whether some motor may be in motor mode.
bool EmergencyStopArmed();
/// Sends the armed stop now and disarms it, as the handlers do. Returns false if none was armed.
/// Async-signal-safe.
bool FireEmergencyStop();

}  // namespace hw
