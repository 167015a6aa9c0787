#pragma once
/// A multilayer perceptron: ReLU hidden layers and a linear output layer, batched.
///
/// Samples are columns at the interface: an input batch is input_dim × batch, Forward's output
/// output_dim × batch. All weights and biases live in one contiguous buffer (layer by layer: W
/// (out × in, column-major), then b (out)) so that the optimiser updates them with one vector
/// operation and the checkpoint writes them with one copy.
///
/// Inside, a batch is stored with samples as rows (a feature's values over the batch contiguous,
/// one vector register per kLanes samples) and the kernels of mlp.cpp multiply it by the weights
/// where they lie: a layer reads each weight once per kLanes samples, broadcast, and packs nothing.
///
/// The learning pass is specialised to a loss on one output per sample (the TD loss on the taken
/// action): ForwardRows evaluates, of the output layer, only that output, and BackwardRows
/// back-propagates its gradient. The output layer then costs a dot product per sample instead of a
/// matrix product, forward and backward.

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace agent {

template <typename Scalar>
class Mlp {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  /// The activations and back-propagated errors of one batch. Make one per batch size with
  /// MakeWorkspace and reuse it: a pass on a batch of the size it was made for allocates nothing.
  struct Workspace {
    int batch = 0;
    int padded_batch = 0;  ///< batch rounded up to whole vectors: the rows of the buffers below
    /// [0] the input, [l] the output of layer l − 1 (the last layer's only for Forward and
    /// ForwardMax); samples as rows.
    std::vector<Matrix> activations;
    std::vector<Matrix> deltas;  ///< per hidden layer: dLoss/d(pre-activation), samples as rows
    Matrix delta_t;              ///< one hidden layer's delta transposed (features as rows)
    Matrix output;               ///< Forward's result, output_dim × batch
    Vector selected;             ///< ForwardRows's result, one per sample
    Vector per_sample;      ///< padded: ForwardRows's sums before the bias, BackwardRows's grad
    std::vector<int> rows;  ///< ForwardRows's output index per sample
    Matrix row_weights;     ///< ForwardRows: W(rows[b], ·) of the output layer in row b
    std::vector<Vector> sample;  ///< batch 1: each layer's output, padded to whole vectors
  };

  /// A network input_dim → hidden[0] → … → hidden.back() → output_dim, parameters zero until
  /// InitializeHe. An empty `hidden` is a linear map. Sizes must be positive (asserted).
  Mlp(int input_dim, std::vector<int> hidden, int output_dim);

  /// He (Kaiming) normal initialisation: W ~ N(0, 2 / fan_in), b = 0, suited to ReLU layers.
  void InitializeHe(std::mt19937_64& rng);

  /// A workspace preallocated for batches of `batch` samples.
  Workspace MakeWorkspace(int batch) const;

  /// Forward pass on `input` (input_dim × ws.batch); returns every output (output_dim × batch), a
  /// reference into `ws`. A single sample runs as matrix-vector products on the weights.
  const Matrix& Forward(const Eigen::Ref<const Matrix>& input, Workspace& ws) const;

  /// Forward pass on `input` (input_dim × ws.batch) that keeps, of each sample b, its largest
  /// output in max[b] and that output's index in argmax[b] (the lowest index among equal ones).
  void ForwardMax(const Eigen::Ref<const Matrix>& input, Workspace& ws, std::span<int> argmax,
                  std::span<Scalar> max) const;

  /// Forward pass on `input` (input_dim × ws.batch) that evaluates, of the output layer, only
  /// output rows[b] of sample b, and keeps the activations in `ws` for BackwardRows. Returns those
  /// outputs (size batch), a reference into `ws`.
  const Vector& ForwardRows(const Eigen::Ref<const Matrix>& input, std::span<const int> rows,
                            Workspace& ws) const;

  /// Back-propagates `grad` (size batch: dLoss/d(output rows[b] of sample b); dLoss/d(any other
  /// output) is zero) through the activations of the last ForwardRows on `ws` and writes
  /// dLoss/dParameters into `gradient` (size num_parameters(), same layout as parameters()); it
  /// overwrites, it does not accumulate.
  void BackwardRows(std::span<const Scalar> grad, Workspace& ws, std::span<Scalar> gradient) const;

  /// The contiguous parameter buffer.
  std::span<Scalar> parameters() { return {parameters_.data(), num_parameters_}; }
  std::span<const Scalar> parameters() const { return {parameters_.data(), num_parameters_}; }
  int num_parameters() const { return static_cast<int>(num_parameters_); }

  int input_dim() const { return sizes_.front(); }
  int output_dim() const { return sizes_.back(); }
  const std::vector<int>& hidden() const { return hidden_; }
  int num_layers() const { return static_cast<int>(sizes_.size()) - 1; }

  /// Parameters (weights and biases) of a network of these sizes, without building it.
  static std::int64_t ParameterCount(int input_dim, const std::vector<int>& hidden, int output_dim);

  /// Multiply-adds of one forward pass for one sample (the weights' count).
  std::int64_t MultiplyAddsPerSample() const;

 private:
  // The hidden layers of a batch: input into ws.activations[0], then layers 0 … L−2.
  void ForwardHidden(const Eigen::Ref<const Matrix>& input, Workspace& ws) const;
  // ForwardHidden, then the output layer into ws.activations.back().
  void ForwardAll(const Eigen::Ref<const Matrix>& input, Workspace& ws) const;
  // One sample: layer after layer as matrix-vector products, the weights as the vectors.
  void ForwardOne(const Eigen::Ref<const Matrix>& input, Workspace& ws) const;

  const Scalar* Weights(int layer) const { return parameters_.data() + weight_offsets_[layer]; }
  const Scalar* Bias(int layer) const { return parameters_.data() + bias_offsets_[layer]; }

  std::vector<int> hidden_;
  std::vector<int> sizes_;           // input, hidden..., output
  std::vector<int> weight_offsets_;  // per layer, into parameters_
  std::vector<int> bias_offsets_;
  std::size_t num_parameters_ = 0;
  // num_parameters_ values, then one vector of zeros: a kernel that reads a weight column as whole
  // vectors may read past the last one (the lanes past a column are never stored).
  std::vector<Scalar> parameters_;
};

extern template class Mlp<float>;
extern template class Mlp<double>;

}  // namespace agent
