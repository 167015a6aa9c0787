#include "agent/adam.h"

#include <cassert>
#include <cmath>

#include <Eigen/Core>

namespace agent {
namespace {

template <typename Scalar>
using VectorMap = Eigen::Map<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>;

}  // namespace

template <typename Scalar>
double ClipGradientNorm(std::span<Scalar> gradient, double max_norm) {
  assert(max_norm > 0);
  VectorMap<Scalar> g(gradient.data(), static_cast<Eigen::Index>(gradient.size()));
  // Accumulate in double: a float sum of 10⁴–10⁵ squares loses digits the clip threshold needs.
  const double norm = std::sqrt(g.template cast<double>().squaredNorm());
  if (norm > max_norm) g *= static_cast<Scalar>(max_norm / norm);
  return norm;
}

template <typename Scalar>
Adam<Scalar>::Adam(int num_parameters, const AdamOptions& options)
    : options_(options), m_(num_parameters, Scalar(0)), v_(num_parameters, Scalar(0)) {
  assert(num_parameters >= 0);
}

template <typename Scalar>
double Adam<Scalar>::Step(std::span<Scalar> parameters, std::span<Scalar> gradient) {
  assert(parameters.size() == m_.size() && gradient.size() == m_.size());
  const auto n = static_cast<Eigen::Index>(m_.size());
  double norm;
  if (options_.max_grad_norm > 0) {
    norm = ClipGradientNorm(gradient, options_.max_grad_norm);
  } else {
    VectorMap<Scalar> g(gradient.data(), n);
    norm = std::sqrt(g.template cast<double>().squaredNorm());
  }
  ++steps_;
  const double t = static_cast<double>(steps_);
  const double bias1 = 1.0 - std::pow(options_.beta1, t);
  const double bias2 = 1.0 - std::pow(options_.beta2, t);
  const auto b1 = static_cast<Scalar>(options_.beta1);
  const auto b2 = static_cast<Scalar>(options_.beta2);
  // p -= lr · m̂ / (sqrt(v̂) + ε) with m̂ = m / bias1, v̂ = v / bias2, written as
  // p -= (lr / bias1) · m / (sqrt(v) / sqrt(bias2) + ε) to fold the corrections into two scalars.
  const auto step = static_cast<Scalar>(options_.lr / bias1);
  const auto inv_sqrt_bias2 = static_cast<Scalar>(1.0 / std::sqrt(bias2));
  const auto eps = static_cast<Scalar>(options_.epsilon);
  VectorMap<Scalar> p(parameters.data(), n);
  VectorMap<Scalar> g(gradient.data(), n);
  VectorMap<Scalar> m(m_.data(), n);
  VectorMap<Scalar> v(v_.data(), n);
  m = b1 * m + (Scalar(1) - b1) * g;
  v = b2 * v + (Scalar(1) - b2) * g.cwiseAbs2();
  p.array() -= step * m.array() / (v.array().sqrt() * inv_sqrt_bias2 + eps);
  return norm;
}

template double ClipGradientNorm<float>(std::span<float>, double);
template double ClipGradientNorm<double>(std::span<double>, double);
template class Adam<float>;
template class Adam<double>;

}  // namespace agent
