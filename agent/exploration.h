#pragma once
/// ε-greedy exploration schedules over environment steps.

#include <cstdint>

namespace agent {

/// How ε moves from its start to its end value.
enum class EpsilonDecay {
  kLinear,       ///< ε(t) = start + (end − start) · t / T, then end
  kExponential,  ///< ε(t) = start · (end / start)^(t / T), then end: the same endpoints, geometric
};

/// ε as a function of the environment step t: start at t = 0, end from t = decay_steps on.
class EpsilonSchedule {
 public:
  /// start, end in [0, 1]; decay_steps ≥ 0 (0 means ε = end at once). For kExponential start and
  /// end must be > 0. Checked by DqnConfig::Validate; asserted here.
  EpsilonSchedule(EpsilonDecay decay, double start, double end, std::int64_t decay_steps);

  /// ε at environment step t ≥ 0.
  double Value(std::int64_t t) const;

  EpsilonDecay decay() const { return decay_; }
  double start() const { return start_; }
  double end() const { return end_; }
  std::int64_t decay_steps() const { return decay_steps_; }

 private:
  EpsilonDecay decay_;
  double start_;
  double end_;
  std::int64_t decay_steps_;
};

}  // namespace agent
