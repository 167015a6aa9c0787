#pragma once
/// The learning rate as a function of the environment step, as ε is (agent/exploration.h).

#include <cstdint>

namespace agent {

/// How the learning rate moves from its start to its end value.
enum class LrDecay {
  kConstant,  ///< lr(t) = start
  kLinear,    ///< lr(t) = start + (end − start) · t / T, then end
  kCosine,    ///< lr(t) = end + (start − end) · (1 + cos(π t / T)) / 2, then end
};

class LearningRateSchedule {
 public:
  /// start, end > 0 and decay_steps ≥ 1 (checked by DqnConfig's ranges; asserted here).
  LearningRateSchedule(LrDecay decay, double start, double end, std::int64_t decay_steps);

  /// The learning rate at environment step t ≥ 0.
  double Value(std::int64_t t) const;

 private:
  LrDecay decay_;
  double start_;
  double end_;
  std::int64_t decay_steps_;
};

}  // namespace agent
