#include "agent/exploration.h"

#include <cmath>

#include "base/demand.h"

namespace agent {

EpsilonSchedule::EpsilonSchedule(EpsilonDecay decay, double start, double end,
                                 std::int64_t decay_steps)
    : decay_(decay), start_(start), end_(end), decay_steps_(decay_steps) {
  GAITLAB_DEMAND(start >= 0 && start <= 1 && end >= 0 && end <= 1 && decay_steps >= 0);
  GAITLAB_DEMAND(decay != EpsilonDecay::kExponential || (start > 0 && end > 0));
}

double EpsilonSchedule::Value(std::int64_t t) const {
  GAITLAB_DEMAND(t >= 0);
  if (t >= decay_steps_) return end_;
  const double fraction = static_cast<double>(t) / static_cast<double>(decay_steps_);
  switch (decay_) {
    case EpsilonDecay::kLinear:
      return start_ + (end_ - start_) * fraction;
    case EpsilonDecay::kExponential:
      return start_ * std::pow(end_ / start_, fraction);
  }
  GAITLAB_DEMAND(false && "unknown EpsilonDecay");
  return end_;
}

}  // namespace agent
