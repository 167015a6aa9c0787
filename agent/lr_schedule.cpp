#include "agent/lr_schedule.h"

#include <cmath>
#include <numbers>

#include "base/demand.h"

namespace agent {

LearningRateSchedule::LearningRateSchedule(LrDecay decay, double start, double end,
                                           std::int64_t decay_steps)
    : decay_(decay), start_(start), end_(end), decay_steps_(decay_steps) {
  GAITLAB_DEMAND(start > 0 && end > 0 && decay_steps >= 1);
}

double LearningRateSchedule::Value(std::int64_t t) const {
  GAITLAB_DEMAND(t >= 0);
  if (decay_ == LrDecay::kConstant) return start_;
  if (t >= decay_steps_) return end_;
  const double fraction = static_cast<double>(t) / static_cast<double>(decay_steps_);
  if (decay_ == LrDecay::kLinear) return start_ + (end_ - start_) * fraction;
  return end_ + (start_ - end_) * 0.5 * (1.0 + std::cos(std::numbers::pi * fraction));
}

}  // namespace agent
