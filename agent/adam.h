#pragma once
/// Adam (Kingma & Ba, 2015) with bias correction and optional gradient-norm clipping, on a flat
/// parameter buffer such as Mlp::parameters().

#include <cstdint>
#include <span>
#include <vector>

namespace agent {

/// Adam's hyper-parameters. No defaults of their own: the Dqn fills every field from DqnConfig,
/// whose Describe holds the defaults and ranges.
struct AdamOptions {
  double lr{};             ///< step size, parameter units per step
  double beta1{};          ///< decay of the first-moment average, [0, 1)
  double beta2{};          ///< decay of the second-moment average, [0, 1)
  double epsilon{};        ///< added to sqrt(v̂) to bound the step, > 0
  double max_grad_norm{};  ///< clip the gradient's L2 norm to this; 0 turns clipping off
};

/// Scales `gradient` in place so its L2 norm is at most max_norm (> 0). Returns the norm before.
template <typename Scalar>
double ClipGradientNorm(std::span<Scalar> gradient, double max_norm);

template <typename Scalar>
class Adam {
 public:
  Adam(int num_parameters, const AdamOptions& options);

  /// One update of `parameters` from `gradient` (clipped in place first when max_grad_norm > 0).
  /// Returns the gradient's L2 norm before clipping.
  double Step(std::span<Scalar> parameters, std::span<Scalar> gradient);

  const AdamOptions& options() const { return options_; }
  /// Updates taken so far (the bias correction's t).
  std::int64_t steps() const { return steps_; }
  /// The first and second moment estimates, for the checkpoint.
  std::span<Scalar> first_moment() { return m_; }
  std::span<Scalar> second_moment() { return v_; }
  std::span<const Scalar> first_moment() const { return m_; }
  std::span<const Scalar> second_moment() const { return v_; }
  void set_steps(std::int64_t steps) { steps_ = steps; }
  /// The step size from the next Step on (a learning-rate schedule).
  void set_lr(double lr) { options_.lr = lr; }

 private:
  AdamOptions options_;
  std::vector<Scalar> m_;
  std::vector<Scalar> v_;
  std::int64_t steps_ = 0;
};

extern template class Adam<float>;
extern template class Adam<double>;

}  // namespace agent
