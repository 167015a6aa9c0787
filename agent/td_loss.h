#pragma once
/// The DQN's TD loss: the Huber loss of Q(s, a) against its target, averaged over the batch.

#include <algorithm>
#include <cassert>
#include <cmath>
#include <span>

#include <Eigen/Core>

namespace agent {

/// Huber loss of one error x with threshold δ: x²/2 for |x| ≤ δ, δ(|x| − δ/2) beyond.
template <typename Scalar>
Scalar Huber(Scalar x, Scalar delta) {
  const Scalar a = std::abs(x);
  return a <= delta ? Scalar(0.5) * x * x : delta * (a - Scalar(0.5) * delta);
}

/// Mean over the batch of Huber(q(actions[b], b) − targets[b]); writes dLoss/dq into grad_q (zero
/// except at the taken actions, where it is clamp(error, −δ, δ) / batch). q and grad_q are
/// num_actions × batch.
template <typename Scalar>
Scalar HuberTdLoss(const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>& q,
                   std::span<const int> actions, std::span<const Scalar> targets, Scalar delta,
                   Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>> grad_q) {
  const auto batch = static_cast<Eigen::Index>(actions.size());
  assert(q.cols() == batch && static_cast<Eigen::Index>(targets.size()) == batch);
  assert(grad_q.rows() == q.rows() && grad_q.cols() == batch);
  grad_q.setZero();
  const Scalar inv_batch = Scalar(1) / static_cast<Scalar>(batch);
  double sum = 0;  // in double: the mean of many float terms
  for (Eigen::Index b = 0; b < batch; ++b) {
    const int a = actions[b];
    assert(a >= 0 && a < q.rows());
    const Scalar error = q(a, b) - targets[b];
    sum += static_cast<double>(Huber(error, delta));
    grad_q(a, b) = std::clamp(error, -delta, delta) * inv_batch;
  }
  return static_cast<Scalar>(sum / static_cast<double>(batch));
}

}  // namespace agent
