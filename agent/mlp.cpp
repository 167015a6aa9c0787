#include "agent/mlp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "agent/simd.h"
#include "base/demand.h"

namespace agent {
namespace {

// He et al. (2015): Var(W) = 2 / fan_in keeps the activations' variance constant through ReLU
// layers.
constexpr double kHeGain = 2.0;

// Register blocking of the product kernel: kBlockVectors vectors of C's rows by kBlockCols of its
// columns accumulate in registers beside the kBlockVectors vectors of A they are made from and one
// broadcast of B: 4 × 6 + 4 + 1 = 29 of AVX-512's 32 registers, 2 × 6 + 2 + 1 = 15 of 16 otherwise.
constexpr int kBlockVectors = simd::kRegisters >= 32 ? 4 : 2;
constexpr int kBlockCols = 6;

// The output layer's row gathers and scatters go sample by sample over this many of its columns
// at a time, so that those columns (16 × 125 outputs: 8 kB) stay in the first-level cache.
constexpr int kRowColumns = 16;

template <typename Scalar>
int RoundUpToLanes(int n) {
  constexpr int kLanes = simd::kLanes<Scalar>;
  return (n + kLanes - 1) / kLanes * kLanes;
}

// C = epilogue(A · B): A is rows × depth, C rows × cols, both column-major; B(r, c) is read as a
// scalar at b[r · b_row_stride + c · b_col_stride], so B can be a weight matrix read either way
// round, or a single sample. `rows` is a multiple of the vector lanes: A's rows are read and C's
// computed a vector at a time (rows past rows_stored are computed and dropped). Each C(i, c) is
// Σ_r A(i, r) B(r, c) in increasing r, one fused multiply-add each, whatever the vector width.
template <typename Scalar>
struct Product {
  int rows = 0;
  int depth = 0;
  int cols = 0;
  const Scalar* a = nullptr;  // column r at a + r · lda
  int lda = 0;
  const Scalar* b = nullptr;
  int b_row_stride = 0;
  int b_col_stride = 0;
  Scalar* c = nullptr;  // column c at c + c · ldc
  int ldc = 0;
  int rows_stored = 0;
  // Epilogue, in this order: + column_bias[c] on column c, + row_bias[i] on row i, max(·, 0) if
  // relu, × [relu_mask(i, c) > 0] with relu_mask laid out as C (ReLU's derivative).
  const Scalar* column_bias = nullptr;
  const Scalar* row_bias = nullptr;
  bool relu = false;
  const Scalar* relu_mask = nullptr;
};

// The first n (< one vector's) lanes of x to out. Out of line: element access would keep x in
// memory in the block kernel's every store.
template <typename Scalar>
[[gnu::noinline]] void StoreLanes(Scalar* out, simd::Vector<Scalar> x, int n) {
  for (int l = 0; l < n; ++l) out[l] = x[l];
}

// kVectors × kCols vectors of C from rows row0… and columns col0…. `p` is a copy: C's stores
// cannot alias it, so its fields stay in registers.
template <typename Scalar, int kVectors, int kCols>
void ProductBlock(const Product<Scalar> p, int row0, int col0) {
  using V = simd::Vector<Scalar>;
  constexpr int kLanes = simd::kLanes<Scalar>;
  // Every loop over the block is unrolled, so that acc lives in registers from start to store.
  V acc[kVectors][kCols];
#pragma GCC unroll 8
  for (int j = 0; j < kCols; ++j) {
#pragma GCC unroll 8
    for (int v = 0; v < kVectors; ++v) acc[v][j] = V{};
  }
  const Scalar* a = p.a + row0;
  const Scalar* b = p.b + static_cast<std::ptrdiff_t>(col0) * p.b_col_stride;
  for (int r = 0; r < p.depth; ++r) {
    V a_r[kVectors];
#pragma GCC unroll 8
    for (int v = 0; v < kVectors; ++v) a_r[v] = simd::Load<V>(a + v * kLanes);
#pragma GCC unroll 8
    for (int j = 0; j < kCols; ++j) {
      const Scalar b_rj = b[j * p.b_col_stride];
#pragma GCC unroll 8
      for (int v = 0; v < kVectors; ++v) acc[v][j] += a_r[v] * b_rj;
    }
    a += p.lda;
    b += p.b_row_stride;
  }
#pragma GCC unroll 8
  for (int j = 0; j < kCols; ++j) {
    const std::ptrdiff_t col = col0 + j;
#pragma GCC unroll 8
    for (int v = 0; v < kVectors; ++v) {
      const int row = row0 + v * kLanes;
      V x = acc[v][j];
      if (p.column_bias != nullptr) x += p.column_bias[col];
      if (p.row_bias != nullptr) x += simd::Load<V>(p.row_bias + row);
      if (p.relu) x = x > V{} ? x : V{};
      if (p.relu_mask != nullptr)
        x = simd::Load<V>(p.relu_mask + col * p.ldc + row) > V{} ? x : V{};
      Scalar* out = p.c + col * p.ldc + row;
      const int n = p.rows_stored - row;
      if (n >= kLanes) {
        simd::Store(out, x);
      } else if (n > 0) {
        StoreLanes(out, x, n);
      }
    }
  }
}

template <typename Scalar>
using Block = void (*)(Product<Scalar>, int, int);

template <typename Scalar, std::size_t... kIndex>
constexpr std::array<Block<Scalar>, sizeof...(kIndex)> BlockTable(std::index_sequence<kIndex...>) {
  return {&ProductBlock<Scalar, static_cast<int>(kIndex) / kBlockCols + 1,
                        static_cast<int>(kIndex) % kBlockCols + 1>...};
}

template <typename Scalar>
void Multiply(const Product<Scalar>& p) {
  constexpr int kLanes = simd::kLanes<Scalar>;
  static constexpr auto kBlocks =
      BlockTable<Scalar>(std::make_index_sequence<kBlockVectors * kBlockCols>());
  GAITLAB_DEMAND(p.rows % kLanes == 0 && p.rows_stored <= p.rows);
  for (int row0 = 0; row0 < p.rows; row0 += kBlockVectors * kLanes) {
    const int vectors = std::min(kBlockVectors, (p.rows - row0) / kLanes);
    for (int col0 = 0; col0 < p.cols; col0 += kBlockCols) {
      const int cols = std::min(kBlockCols, p.cols - col0);
      kBlocks[(vectors - 1) * kBlockCols + cols - 1](p, row0, col0);
    }
  }
}

// The lanes of a and b, in the order that swaps bit kBit of the lane index with bit kBit of the
// row index, for the rows pair (i, i + kBit) of a block held as one row per vector: `low` is the
// new row i, the other the new row i + kBit. After every bit's swap, the block is transposed.
template <int kBit, bool kLow, typename V, std::size_t... kLane>
V SwapLanes(V a, V b, std::index_sequence<kLane...>) {
  constexpr std::size_t kN = sizeof...(kLane);
  if constexpr (kLow) {
    return __builtin_shufflevector(a, b, ((kLane & kBit) ? kN + kLane - kBit : kLane)...);
  } else {
    return __builtin_shufflevector(a, b, ((kLane & kBit) ? kN + kLane : kLane + kBit)...);
  }
}

template <int kBit, typename V, int kLanes>
void TransposeStage(V (&rows)[kLanes]) {
  if constexpr (kBit > 0) {
    const auto lanes = std::make_index_sequence<kLanes>();
    for (int i = 0; i < kLanes; ++i) {
      if ((i & kBit) != 0) continue;
      const V low = SwapLanes<kBit, true>(rows[i], rows[i + kBit], lanes);
      rows[i + kBit] = SwapLanes<kBit, false>(rows[i], rows[i + kBit], lanes);
      rows[i] = low;
    }
    TransposeStage<kBit / 2>(rows);
  }
}

// dst(c, r) = src(r, c) for r < rows, c < cols, both column-major: whole blocks of lanes × lanes in
// registers (log2(lanes) rounds of shuffles), the edges element by element.
template <typename Scalar>
void Transpose(const Scalar* src, int ld_src, int rows, int cols, Scalar* dst, int ld_dst) {
  using V = simd::Vector<Scalar>;
  constexpr int kLanes = simd::kLanes<Scalar>;
  auto at = [](auto* m, int ld, int r, int c) -> auto& {
    return m[r + static_cast<std::ptrdiff_t>(c) * ld];
  };
  const int whole_rows = rows - rows % kLanes;
  const int whole_cols = cols - cols % kLanes;
  for (int r0 = 0; r0 < whole_rows; r0 += kLanes) {
    for (int c0 = 0; c0 < whole_cols; c0 += kLanes) {
      V block[kLanes];
#pragma GCC unroll 16
      for (int i = 0; i < kLanes; ++i) block[i] = simd::Load<V>(&at(src, ld_src, r0, c0 + i));
      TransposeStage<kLanes / 2>(block);
#pragma GCC unroll 16
      for (int j = 0; j < kLanes; ++j) simd::Store(&at(dst, ld_dst, c0, r0 + j), block[j]);
    }
    for (int c = whole_cols; c < cols; ++c) {
      for (int r = r0; r < r0 + kLanes; ++r) at(dst, ld_dst, c, r) = at(src, ld_src, r, c);
    }
  }
  for (int c = 0; c < cols; ++c) {
    for (int r = whole_rows; r < rows; ++r) at(dst, ld_dst, c, r) = at(src, ld_src, r, c);
  }
}

}  // namespace

template <typename Scalar>
Mlp<Scalar>::Mlp(int input_dim, std::vector<int> hidden, int output_dim)
    : hidden_(std::move(hidden)) {
  GAITLAB_DEMAND(input_dim > 0 && output_dim > 0);
  sizes_.push_back(input_dim);
  for (int h : hidden_) {
    GAITLAB_DEMAND(h > 0);
    sizes_.push_back(h);
  }
  sizes_.push_back(output_dim);
  int offset = 0;
  for (int l = 0; l < num_layers(); ++l) {
    weight_offsets_.push_back(offset);
    offset += sizes_[l + 1] * sizes_[l];
    bias_offsets_.push_back(offset);
    offset += sizes_[l + 1];
  }
  num_parameters_ = offset;
  parameters_.assign(num_parameters_ + simd::kLanes<Scalar>, Scalar(0));
}

template <typename Scalar>
std::int64_t Mlp<Scalar>::ParameterCount(int input_dim, const std::vector<int>& hidden,
                                         int output_dim) {
  std::int64_t count = 0;
  std::int64_t in = input_dim;
  for (const int out : hidden) {
    count += (in + 1) * out;
    in = out;
  }
  return count + (in + 1) * output_dim;
}

template <typename Scalar>
void Mlp<Scalar>::InitializeHe(std::mt19937_64& rng) {
  for (int l = 0; l < num_layers(); ++l) {
    std::normal_distribution<double> normal(0.0, std::sqrt(kHeGain / sizes_[l]));
    const int n_weights = sizes_[l + 1] * sizes_[l];
    for (int i = 0; i < n_weights; ++i) {
      parameters_[weight_offsets_[l] + i] = static_cast<Scalar>(normal(rng));
    }
    for (int i = 0; i < sizes_[l + 1]; ++i) parameters_[bias_offsets_[l] + i] = Scalar(0);
  }
}

template <typename Scalar>
typename Mlp<Scalar>::Workspace Mlp<Scalar>::MakeWorkspace(int batch) const {
  GAITLAB_DEMAND(batch > 0);
  Workspace ws;
  ws.batch = batch;
  ws.padded_batch = RoundUpToLanes<Scalar>(batch);
  int widest_hidden = 0;
  for (int l = 0; l <= num_layers(); ++l) {
    ws.activations.push_back(Matrix::Zero(ws.padded_batch, sizes_[l]));
    if (l > 0 && l < num_layers()) {
      ws.deltas.push_back(Matrix::Zero(ws.padded_batch, sizes_[l]));
      widest_hidden = std::max(widest_hidden, sizes_[l]);
    }
  }
  ws.delta_t = Matrix::Zero(RoundUpToLanes<Scalar>(widest_hidden), ws.padded_batch);
  ws.output = Matrix::Zero(output_dim(), batch);
  ws.selected = Vector::Zero(batch);
  ws.per_sample = Vector::Zero(ws.padded_batch);
  ws.rows.assign(batch, 0);
  ws.row_weights = Matrix::Zero(ws.padded_batch, sizes_[num_layers() - 1]);
  if (batch == 1) {
    for (int l = 0; l < num_layers(); ++l) {
      ws.sample.push_back(Vector::Zero(RoundUpToLanes<Scalar>(sizes_[l + 1])));
    }
  }
  return ws;
}

template <typename Scalar>
void Mlp<Scalar>::ForwardHidden(const Eigen::Ref<const Matrix>& input, Workspace& ws) const {
  GAITLAB_DEMAND(input.rows() == input_dim() && input.cols() == ws.batch);
  ws.activations[0].topRows(ws.batch) = input.transpose();
  for (int l = 0; l + 1 < num_layers(); ++l) {
    Multiply<Scalar>({.rows = ws.padded_batch,
                      .depth = sizes_[l],
                      .cols = sizes_[l + 1],
                      .a = ws.activations[l].data(),
                      .lda = ws.padded_batch,
                      .b = Weights(l),
                      .b_row_stride = sizes_[l + 1],
                      .b_col_stride = 1,
                      .c = ws.activations[l + 1].data(),
                      .ldc = ws.padded_batch,
                      .rows_stored = ws.padded_batch,
                      .column_bias = Bias(l),
                      .relu = true});
  }
}

template <typename Scalar>
void Mlp<Scalar>::ForwardOne(const Eigen::Ref<const Matrix>& input, Workspace& ws) const {
  GAITLAB_DEMAND(input.rows() == input_dim() && input.cols() == 1 && ws.batch == 1);
  // Rows of W as vectors (a column of W is contiguous), the sample's values broadcast: the kernel
  // reads past a column into the next, into lanes it drops.
  const Scalar* x = input.data();
  for (int l = 0; l < num_layers(); ++l) {
    const int rows = RoundUpToLanes<Scalar>(sizes_[l + 1]);
    Multiply<Scalar>({.rows = rows,
                      .depth = sizes_[l],
                      .cols = 1,
                      .a = Weights(l),
                      .lda = sizes_[l + 1],
                      .b = x,
                      .b_row_stride = 1,
                      .b_col_stride = 0,
                      .c = ws.sample[l].data(),
                      .ldc = rows,
                      .rows_stored = rows,
                      .row_bias = Bias(l),
                      .relu = l + 1 < num_layers()});
    x = ws.sample[l].data();
  }
  ws.output.col(0) = ws.sample.back().head(output_dim());
}

template <typename Scalar>
void Mlp<Scalar>::ForwardAll(const Eigen::Ref<const Matrix>& input, Workspace& ws) const {
  ForwardHidden(input, ws);
  const int last = num_layers() - 1;
  Multiply<Scalar>({.rows = ws.padded_batch,
                    .depth = sizes_[last],
                    .cols = output_dim(),
                    .a = ws.activations[last].data(),
                    .lda = ws.padded_batch,
                    .b = Weights(last),
                    .b_row_stride = output_dim(),
                    .b_col_stride = 1,
                    .c = ws.activations[last + 1].data(),
                    .ldc = ws.padded_batch,
                    .rows_stored = ws.padded_batch,
                    .column_bias = Bias(last)});
}

template <typename Scalar>
const typename Mlp<Scalar>::Matrix& Mlp<Scalar>::Forward(const Eigen::Ref<const Matrix>& input,
                                                         Workspace& ws) const {
  if (ws.batch == 1) {
    ForwardOne(input, ws);
  } else {
    ForwardAll(input, ws);
    ws.output = ws.activations.back().topRows(ws.batch).transpose();
  }
  return ws.output;
}

template <typename Scalar>
void Mlp<Scalar>::ForwardMax(const Eigen::Ref<const Matrix>& input, Workspace& ws,
                             std::span<int> argmax, std::span<Scalar> max) const {
  GAITLAB_DEMAND(static_cast<int>(argmax.size()) == ws.batch &&
                 static_cast<int>(max.size()) == ws.batch);
  ForwardAll(input, ws);
  // A vector of samples at a time over the outputs, in increasing index: a later output replaces
  // the best only when strictly larger, so ties keep the lowest index.
  using V = simd::Vector<Scalar>;
  using Index = std::conditional_t<sizeof(Scalar) == 4, std::int32_t, std::int64_t>;
  using IndexV = simd::Vector<Index>;
  constexpr int kLanes = simd::kLanes<Scalar>;
  const Matrix& y = ws.activations.back();
  for (int b0 = 0; b0 < ws.padded_batch; b0 += kLanes) {
    V best = simd::Load<V>(y.col(0).data() + b0);
    IndexV best_index{};
    for (int a = 1; a < output_dim(); ++a) {
      const V q = simd::Load<V>(y.col(a).data() + b0);
      const auto larger = q > best;
      best = larger ? q : best;
      best_index = larger ? IndexV{} + a : best_index;
    }
    for (int l = 0; l < kLanes && b0 + l < ws.batch; ++l) {
      max[b0 + l] = best[l];
      argmax[b0 + l] = static_cast<int>(best_index[l]);
    }
  }
}

template <typename Scalar>
const typename Mlp<Scalar>::Vector& Mlp<Scalar>::ForwardRows(const Eigen::Ref<const Matrix>& input,
                                                             std::span<const int> rows,
                                                             Workspace& ws) const {
  GAITLAB_DEMAND(static_cast<int>(rows.size()) == ws.batch);
  ForwardHidden(input, ws);
  // One output per sample: its row of W gathered beside the sample (row_weights, kept for
  // BackwardRows), then a dot product with the last activations, a vector of samples at a time, in
  // the kernel's order (increasing input index, then the bias).
  using V = simd::Vector<Scalar>;
  constexpr int kLanes = simd::kLanes<Scalar>;
  const int last = num_layers() - 1;
  const int in = sizes_[last];
  const int out = output_dim();
  const Scalar* w = Weights(last);
  const Scalar* bias = Bias(last);
  for (int b = 0; b < ws.batch; ++b) {
    GAITLAB_DEMAND(rows[b] >= 0 && rows[b] < out);
    ws.rows[b] = rows[b];
  }
  const int ld = ws.padded_batch;
  for (int k0 = 0; k0 < in; k0 += kRowColumns) {
    const int k_end = std::min(in, k0 + kRowColumns);
    for (int b = 0; b < ws.batch; ++b) {
      const Scalar* w_row = w + rows[b];
      Scalar* row_weights_b = ws.row_weights.data() + b;
      for (int k = k0; k < k_end; ++k) row_weights_b[k * ld] = w_row[k * out];
    }
  }
  const Matrix& h = ws.activations[last];
  for (int b0 = 0; b0 < ws.padded_batch; b0 += kLanes) {
    V sum{};
    for (int k = 0; k < in; ++k) {
      sum += simd::Load<V>(h.col(k).data() + b0) * simd::Load<V>(ws.row_weights.col(k).data() + b0);
    }
    simd::Store(ws.per_sample.data() + b0, sum);
  }
  for (int b = 0; b < ws.batch; ++b) ws.selected[b] = ws.per_sample[b] + bias[rows[b]];
  return ws.selected;
}

template <typename Scalar>
void Mlp<Scalar>::BackwardRows(std::span<const Scalar> grad, Workspace& ws,
                               std::span<Scalar> gradient) const {
  GAITLAB_DEMAND(static_cast<int>(gradient.size()) == num_parameters());
  GAITLAB_DEMAND(static_cast<int>(grad.size()) == ws.batch);
  const int batch = ws.batch;
  const int last = num_layers() - 1;
  const int out = output_dim();

  // Output layer, whose gradient is grad[b] at output rows[b] of sample b and zero elsewhere:
  // dL/dW(rows[b], k) += grad[b] · h(b, k) and dL/db(rows[b]) += grad[b], samples in order (each
  // element sums its samples in increasing b).
  {
    const int in = sizes_[last];
    const Matrix& h = ws.activations[last];
    Scalar* grad_w = gradient.data() + weight_offsets_[last];
    Scalar* grad_b = gradient.data() + bias_offsets_[last];
    std::fill(grad_w, grad_w + static_cast<std::ptrdiff_t>(in) * out, Scalar(0));
    std::fill(grad_b, grad_b + out, Scalar(0));
    const int ld = ws.padded_batch;
    for (int k0 = 0; k0 < in; k0 += kRowColumns) {
      const int k_end = std::min(in, k0 + kRowColumns);
      for (int b = 0; b < batch; ++b) {
        const Scalar g = grad[b];
        Scalar* grad_w_row = grad_w + ws.rows[b];
        const Scalar* h_b = h.data() + b;
        for (int k = k0; k < k_end; ++k) grad_w_row[k * out] += g * h_b[k * ld];
      }
    }
    for (int b = 0; b < batch; ++b) grad_b[ws.rows[b]] += grad[b];
    if (last == 0) return;
    // δ of the last hidden layer: grad[b] · W(rows[b], k) where unit k was active (ReLU'(z) =
    // [relu(z) > 0]: the stored output decides it).
    using V = simd::Vector<Scalar>;
    constexpr int kLanes = simd::kLanes<Scalar>;
    std::copy(grad.begin(), grad.end(), ws.per_sample.data());
    ws.per_sample.tail(ws.padded_batch - batch).setZero();
    Matrix& delta = ws.deltas[last - 1];
    for (int b0 = 0; b0 < ws.padded_batch; b0 += kLanes) {
      const V g = simd::Load<V>(ws.per_sample.data() + b0);
      for (int k = 0; k < in; ++k) {
        const V h_k = simd::Load<V>(h.col(k).data() + b0);
        const V delta_k = g * simd::Load<V>(ws.row_weights.col(k).data() + b0);
        simd::Store(delta.col(k).data() + b0, h_k > V{} ? delta_k : V{});
      }
    }
  }

  // Hidden layers, top down.
  static constexpr Scalar kOne = 1;
  for (int l = last - 1; l >= 0; --l) {
    const int n_out = sizes_[l + 1];
    const int n_in = sizes_[l];
    const int n_out_rows = RoundUpToLanes<Scalar>(n_out);
    const Matrix& x = ws.activations[l];
    const Matrix& delta = ws.deltas[l];
    // dL/dW = Σ_b δ(b, ·)ᵀ x(b, ·) runs over the batch: the kernel takes δ with features as rows.
    Transpose(delta.data(), ws.padded_batch, batch, n_out, ws.delta_t.data(),
              static_cast<int>(ws.delta_t.rows()));
    Multiply<Scalar>({.rows = n_out_rows,
                      .depth = batch,
                      .cols = n_in,
                      .a = ws.delta_t.data(),
                      .lda = static_cast<int>(ws.delta_t.rows()),
                      .b = x.data(),
                      .b_row_stride = 1,
                      .b_col_stride = ws.padded_batch,
                      .c = gradient.data() + weight_offsets_[l],
                      .ldc = n_out,
                      .rows_stored = n_out});
    // dL/db = Σ_b δ(b, ·): the same product with a column of ones.
    Multiply<Scalar>({.rows = n_out_rows,
                      .depth = batch,
                      .cols = 1,
                      .a = ws.delta_t.data(),
                      .lda = static_cast<int>(ws.delta_t.rows()),
                      .b = &kOne,
                      .c = gradient.data() + bias_offsets_[l],
                      .ldc = n_out,
                      .rows_stored = n_out});
    if (l == 0) break;
    // δ of layer l − 1: δ · W where its unit was active.
    Multiply<Scalar>({.rows = ws.padded_batch,
                      .depth = n_out,
                      .cols = n_in,
                      .a = delta.data(),
                      .lda = ws.padded_batch,
                      .b = Weights(l),
                      .b_row_stride = 1,
                      .b_col_stride = n_out,
                      .c = ws.deltas[l - 1].data(),
                      .ldc = ws.padded_batch,
                      .rows_stored = ws.padded_batch,
                      .relu_mask = x.data()});
  }
}

template <typename Scalar>
std::int64_t Mlp<Scalar>::MultiplyAddsPerSample() const {
  std::int64_t n = 0;
  for (int l = 0; l < num_layers(); ++l) n += static_cast<std::int64_t>(sizes_[l]) * sizes_[l + 1];
  return n;
}

template class Mlp<float>;
template class Mlp<double>;

}  // namespace agent
