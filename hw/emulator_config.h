#pragma once
/// How the motor emulator (hw/motor_emulator.h) behaves and which faults it injects: the
/// experiment file's `emulator` section. A config struct only: experiment files and --list-keys
/// read it without the emulator's threads.

#include <cstdint>

#include "base/fields.h"

namespace hw {

/// The emulated motors' behaviour and the faults they inject: the experiment file's `emulator`
/// section (`gaitlab emulate --drop …` sets the fault keys from its command line). The CAN ids are
/// the real limb's (MotorBusConfig), the motors and their mounting the limb's
/// (sim2d::Plant::motor).
struct EmulatorConfig {
  /// The AK firmware's command timeout is 25 ms.
  double limp_timeout_s{0.025};
  /// As T-Motor AK firmware does.
  bool long_replies{true};
  int temperature_c{30};
  /// A lost frame has no effect and gets no reply.
  double drop_probability{0.0};
  double delay_ms{0.0};
  /// A flipped bit, a cut length or a wrong motor id.
  double garble_probability{0.0};
  double powered_after_s{0.0};
  double silent_after_s{0.0};
  int silent_joint{0};
  /// The motor faults below are off at their defaults (0).
  double fault_after_s{0.0};
  int fault_joint{0};
  int fault_error_code{0};
  double fault_heating_c_per_s{0.0};
  double fault_drift_rad_s{0.0};
  double fault_delay_growth_ms_per_s{0.0};
  /// The firmware it stands in for never waits for a CPU: the emulator asks for SCHED_FIFO (root
  /// or CAP_SYS_NICE; refused, it runs on under the default scheduler and says so).
  int realtime_priority{20};
  /// A tick later than this behind the wall clock is logged (at most once a second): a starved
  /// emulator's replies and simulated limb are that late, which the limb reads as a faulty motor.
  double lag_warn_ms{5.0};
  /// Seed of the fault generator (not a key: derived from the experiment's seed).
  uint64_t seed{1};
  /// Keep a log of every frame received and sent, for tests and post-mortems (not a key).
  bool record_wire{false};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    v.Field("limp_timeout_s", limp_timeout_s, "s", Range::Closed(0.001, 10),
            "a motor goes limp this long after its last command (firmware: 25 ms)");
    v.Flag("long_replies", long_replies, "8-byte replies with temperature and error code");
    v.Field("temperature_c", temperature_c, "°C", Range::Closed(-20, 127),
            "temperature the emulated motors report");
    v.Field("realtime_priority", realtime_priority, "1", Range::Closed(0, 99),
            "SCHED_FIFO priority the emulator asks for (0: the default scheduler)");
    v.Field("lag_warn_ms", lag_warn_ms, "ms", Range::Closed(0.1, 1000),
            "a tick that runs this late behind the wall clock is logged");
    v.Field("drop_probability", drop_probability, "1", Range::Closed(0, 1),
            "probability that a received frame is lost");
    v.Field("delay_ms", delay_ms, "ms", Range::Closed(0, 1000),
            "every reply is sent this much later");
    v.Field("garble_probability", garble_probability, "1", Range::Closed(0, 1),
            "probability that a reply is corrupted");
    v.Field("powered_after_s", powered_after_s, "s", Range::Closed(0, 1e6),
            "the motors hear and send nothing until this long after the first frame addressed to "
            "them (a drive powered up late; 0 = at once); the faults' times count from power-up");
    v.Field("silent_after_s", silent_after_s, "s", Range::Closed(0, 1e6),
            "the motors stop answering this long after the first frame they see (0 = never)");
    v.Field("silent_joint", silent_joint, "1", Range::Closed(0, 3),
            "which joint falls silent: 1–3, or 0 for all three");
    v.Field("fault_after_s", fault_after_s, "s", Range::Closed(0, 1e6),
            "the motor faults below begin this long after the first frame the motors see");
    v.Field("fault_joint", fault_joint, "1", Range::Closed(0, 3),
            "which motor the faults below hit: 1–3, or 0 for all three");
    v.Field("fault_error_code", fault_error_code, "1", Range::Closed(0, 255),
            "error code it then reports (AK: 1 over-temperature … 6 phase current unbalance; "
            "ODrive: the heartbeat's axis error, e.g. 64 motor failed)");
    v.Field("fault_heating_c_per_s", fault_heating_c_per_s, "°C/s", Range::Closed(-1000, 1000),
            "its temperature then changes at this rate from temperature_c (within −128…127 °C; an "
            "ODrive reports none, its thermistor's over-temperature error from 120 °C)");
    v.Field("fault_drift_rad_s", fault_drift_rad_s, "rad/s", Range::Closed(-100, 100),
            "its reported joint angle then drifts from the true one at this rate");
    v.Field("fault_delay_growth_ms_per_s", fault_delay_growth_ms_per_s, "ms/s",
            Range::Closed(0, 1000),
            "its replies' delay then grows at this rate from delay_ms (up to 1000 ms)");
  }
};

}  // namespace hw
