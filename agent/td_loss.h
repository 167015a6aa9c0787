#pragma once
/// The DQN's TD loss: the Huber loss of Q(s, a) against its target, averaged over the batch.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>

#include "base/demand.h"

namespace agent {

/// Huber loss of one error x with threshold δ: x²/2 for |x| ≤ δ, δ(|x| − δ/2) beyond.
template <typename Scalar>
Scalar Huber(Scalar x, Scalar delta) {
  const Scalar a = std::abs(x);
  return a <= delta ? Scalar(0.5) * x * x : delta * (a - Scalar(0.5) * delta);
}

/// Mean over the batch of Huber(q[b] − targets[b]), q[b] being Q(s_b, a_b) of the taken action
/// (Mlp::ForwardRows); writes dLoss/dq[b] = clamp(error, −δ, δ) / batch into grad. All three have
/// one entry per sample.
template <typename Scalar>
Scalar HuberTdLoss(std::span<const Scalar> q, std::span<const Scalar> targets, Scalar delta,
                   std::span<Scalar> grad) {
  const std::size_t batch = q.size();
  GAITLAB_DEMAND(targets.size() == batch && grad.size() == batch);
  const Scalar inv_batch = Scalar(1) / static_cast<Scalar>(batch);
  double sum = 0;  // in double: the mean of many float terms
  for (std::size_t b = 0; b < batch; ++b) {
    const Scalar error = q[b] - targets[b];
    sum += static_cast<double>(Huber(error, delta));
    grad[b] = std::clamp(error, -delta, delta) * inv_batch;
  }
  return static_cast<Scalar>(sum / static_cast<double>(batch));
}

}  // namespace agent
