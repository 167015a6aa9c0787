#pragma once
/// The real limb's timing statistics (docs/design.md §8): how late each control step's wait ended
/// after its deadline (the loop's jitter), how long the motors went between two commands, and how
/// long each motor took to answer a command. The control loop records; the log, summary.json and
/// the live page read.

#include <cstdint>
#include <string>
#include <vector>

#include "hw/percentiles.h"

namespace hw {

class LoopTiming {
 public:
  /// Reserves room for a run of a few minutes at 100 Hz, so that the loop does not reallocate.
  LoopTiming();

  /// One step's wait ended `late_s` after its deadline.
  void AddJitter(double late_s) { jitter_samples_s_.push_back(late_s); }
  /// A command went out `gap_s` after the one before it (the longest gap of the motors).
  void AddCommandGap(double gap_s) { command_gap_samples_s_.push_back(gap_s); }
  /// A motor's first reading `latency_s` after the step's command.
  void AddLatency(double latency_s) { latency_samples_s_.push_back(latency_s); }

  /// Loop jitter, s.
  Percentiles jitter_s() const { return ComputePercentiles(jitter_samples_s_); }
  /// Gaps between commands, s: the loop's own pauses, which the drives' watchdog sees.
  Percentiles command_gap_s() const { return ComputePercentiles(command_gap_samples_s_); }
  /// Command-to-reply latency, s.
  Percentiles latency_s() const { return ComputePercentiles(latency_samples_s_); }
  const std::vector<double>& jitter_samples_s() const { return jitter_samples_s_; }
  const std::vector<double>& latency_samples_s() const { return latency_samples_s_; }

  /// One line for the log: jitter, command gap and latency percentiles, then the loop's missed and
  /// rejected replies and its overruns.
  std::string Summary(uint64_t replies_missed, uint64_t replies_rejected, uint64_t overruns) const;

 private:
  std::vector<double> jitter_samples_s_;
  std::vector<double> command_gap_samples_s_;
  std::vector<double> latency_samples_s_;
};

}  // namespace hw
