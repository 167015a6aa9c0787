#include "hw/loop_timing.h"

#include "base/format.h"
#include "sim2d/limb.h"

namespace hw {

LoopTiming::LoopTiming() {
  constexpr size_t kReservedSamples = 1 << 16;
  jitter_samples_s_.reserve(kReservedSamples);
  command_gap_samples_s_.reserve(2 * kReservedSamples);
  latency_samples_s_.reserve(kReservedSamples * sim2d::kNumJoints);
}

std::string LoopTiming::Summary(uint64_t replies_missed, uint64_t replies_rejected,
                                uint64_t overruns) const {
  const Percentiles j = jitter_s();
  const Percentiles g = command_gap_s();
  const Percentiles l = latency_s();
  constexpr double kUsPerS = 1e6;
  auto us = [&](double s) { return base::FormatFixed(s * kUsPerS, 0); };
  return "loop jitter p50/p95/p99/max " + us(j.p50) + "/" + us(j.p95) + "/" + us(j.p99) + "/" +
         us(j.max) + " us over " + std::to_string(j.count) + " steps; command gap p99/max " +
         us(g.p99) + "/" + us(g.max) + " us; command-to-reply latency p50/p95/p99/max " +
         us(l.p50) + "/" + us(l.p95) + "/" + us(l.p99) + "/" + us(l.max) + " us over " +
         std::to_string(l.count) + " replies; " + std::to_string(replies_missed) +
         " replies missed, " + std::to_string(replies_rejected) + " rejected, " +
         std::to_string(overruns) + " overruns";
}

}  // namespace hw
