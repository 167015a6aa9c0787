#pragma once
/// The process-wide stop request that SIGINT, SIGTERM and the other stop signals raise
/// (docs/design.md §8): a lock-free flag the control loops poll, so a signal never interrupts a
/// stop half-way.

#include <atomic>

namespace hw {

/// The flag the stop signals set (lock-free, async-signal-safe).
std::atomic<bool>& StopRequested();
/// Installs handlers of the stop signals (SIGINT, SIGTERM, SIGHUP for a lost terminal, SIGUSR1,
/// SIGUSR2, SIGALRM) that set StopRequested(), record the first signal and count them all. They
/// stay installed: a stop, once begun, finishes. A further signal ends the process the default way
/// only while no motor is in motor mode (EmergencyStopArmed() is false), so a second Ctrl-C during
/// a stop is counted and waits for the stop, and one after it kills a program that hangs.
void InstallStopSignalHandlers();
/// The first signal that set the flag (0 if none or set by hand), for messages.
int StopSignal();
/// How many stop signals arrived since the last ClearStopRequest.
int StopSignalCount();
/// Clears the flag, the recorded signal and the count (tests, or a program that handles a stop
/// and goes on).
void ClearStopRequest();

}  // namespace hw
