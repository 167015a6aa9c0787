#include "agent/adam.h"

#include <cmath>
#include <cstddef>
#include <cstring>

#include "agent/simd.h"
#include "base/demand.h"

namespace agent {
namespace {

// Squared norms are summed in double, in 4 × 8 interleaved partial sums whatever the vector width
// (element i goes to sum i mod 32), so the result does not depend on the build's target; four
// independent chains of 8 keep the adder busy.
constexpr int kNormLanes = 8;
constexpr int kNormChains = 4;

template <typename Scalar>
double SquaredNorm(std::span<const Scalar> x) {
  using Chunk = simd::Vector<Scalar, kNormLanes* static_cast<int>(sizeof(Scalar))>;
  using Sums = simd::Vector<double, kNormLanes* static_cast<int>(sizeof(double))>;
  constexpr std::size_t kStride = kNormLanes * kNormChains;
  const std::size_t n = x.size();
  const std::size_t whole = n - n % kStride;
  Sums sums[kNormChains] = {};
  for (std::size_t i = 0; i < whole; i += kStride) {
    for (int c = 0; c < kNormChains; ++c) {
      // Not simd::Load: Chunk and Sums are wider than a register in some builds, and returning
      // one from a function would change the ABI there.
      Chunk chunk;
      std::memcpy(&chunk, x.data() + i + c * kNormLanes, sizeof(chunk));
      const Sums v = __builtin_convertvector(chunk, Sums);
      sums[c] += v * v;
    }
  }
  for (std::size_t i = whole; i < n; ++i) {
    sums[i % kStride / kNormLanes][i % kNormLanes] += double(x[i]) * double(x[i]);
  }
  double total = 0;
  for (int c = 0; c < kNormChains; ++c) {
    for (int l = 0; l < kNormLanes; ++l) total += sums[c][l];
  }
  return total;
}

}  // namespace

template <typename Scalar>
double ClipGradientNorm(std::span<Scalar> gradient, double max_norm) {
  GAITLAB_DEMAND(max_norm > 0);
  // Accumulate in double: a float sum of 10⁴–10⁵ squares loses digits the clip threshold needs.
  const double norm = std::sqrt(SquaredNorm<Scalar>(gradient));
  if (norm > max_norm) {
    const auto scale = static_cast<Scalar>(max_norm / norm);
    for (Scalar& g : gradient) g *= scale;
  }
  return norm;
}

template <typename Scalar>
Adam<Scalar>::Adam(int num_parameters, const AdamOptions& options)
    : options_(options), m_(num_parameters, Scalar(0)), v_(num_parameters, Scalar(0)) {
  GAITLAB_DEMAND(num_parameters >= 0);
}

template <typename Scalar>
double Adam<Scalar>::Step(std::span<Scalar> parameters, std::span<Scalar> gradient) {
  GAITLAB_DEMAND(parameters.size() == m_.size() && gradient.size() == m_.size());
  const double norm = std::sqrt(SquaredNorm<Scalar>(gradient));
  // Clipping scales the gradient in place (as ClipGradientNorm), within the update's one pass.
  const bool clip = options_.max_grad_norm > 0 && norm > options_.max_grad_norm;
  const auto scale = static_cast<Scalar>(clip ? options_.max_grad_norm / norm : 1.0);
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
  // One pass over every array, whole vectors then the tail; the same arithmetic on either.
  auto update = [&](auto& p, auto& g, auto& m, auto& v, auto sqrt) {
    if (clip) g *= scale;
    m = b1 * m + (Scalar(1) - b1) * g;
    v = b2 * v + (Scalar(1) - b2) * g * g;
    p -= step * m / (sqrt(v) * inv_sqrt_bias2 + eps);
  };
  using V = simd::Vector<Scalar>;
  constexpr int kLanes = simd::kLanes<Scalar>;
  const std::size_t n = m_.size();
  const std::size_t whole = n - n % kLanes;
  auto sqrt_lanes = [](V x) {
    for (int l = 0; l < kLanes; ++l) x[l] = std::sqrt(x[l]);  // vsqrtps: see -fno-math-errno
    return x;
  };
  for (std::size_t i = 0; i < whole; i += kLanes) {
    V p = simd::Load<V>(parameters.data() + i);
    V g = simd::Load<V>(gradient.data() + i);
    V m = simd::Load<V>(m_.data() + i);
    V v = simd::Load<V>(v_.data() + i);
    update(p, g, m, v, sqrt_lanes);
    simd::Store(parameters.data() + i, p);
    if (clip) simd::Store(gradient.data() + i, g);
    simd::Store(m_.data() + i, m);
    simd::Store(v_.data() + i, v);
  }
  for (std::size_t i = whole; i < n; ++i) {
    update(parameters[i], gradient[i], m_[i], v_[i], [](Scalar x) { return std::sqrt(x); });
  }
  return norm;
}

template double ClipGradientNorm<float>(std::span<float>, double);
template double ClipGradientNorm<double>(std::span<double>, double);
template class Adam<float>;
template class Adam<double>;

}  // namespace agent
