// The MLP's backward pass against central finite differences of the real TD loss, in double; the
// forward passes against each other.

#include "agent/mlp.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "agent/td_loss.h"

namespace agent {
namespace {

using Net = Mlp<double>;
using Matrix = Net::Matrix;

struct Batch {
  Matrix x;
  std::vector<int> actions;
  std::vector<double> targets;
};

// A random batch whose TD errors q(a) − y all have magnitude in [lo, hi] · δ (so the Huber loss is
// in one region, away from its kink at |error| = δ).
Batch RandomBatch(const Net& net, int batch, double delta, double lo, double hi,
                  std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> magnitude(lo, hi);
  std::uniform_int_distribution<int> action(0, net.output_dim() - 1);
  Batch b;
  b.x = Matrix(net.input_dim(), batch);
  for (Eigen::Index i = 0; i < b.x.size(); ++i) b.x.data()[i] = normal(rng);
  Net::Workspace ws = net.MakeWorkspace(batch);
  const Matrix q = net.Forward(b.x, ws);
  for (int i = 0; i < batch; ++i) {
    b.actions.push_back(action(rng));
    const double sign = (i % 2 == 0) ? 1.0 : -1.0;
    b.targets.push_back(q(b.actions[i], i) - sign * magnitude(rng) * delta);
  }
  return b;
}

// The TD loss through the full forward pass: Forward's every output, the taken ones picked.
double Loss(const Net& net, const Batch& b, double delta) {
  const int batch = static_cast<int>(b.actions.size());
  Net::Workspace ws = net.MakeWorkspace(batch);
  const Matrix& q = net.Forward(b.x, ws);
  std::vector<double> q_taken(batch), grad(batch);
  for (int i = 0; i < batch; ++i) q_taken[i] = q(b.actions[i], i);
  return HuberTdLoss<double>(q_taken, b.targets, delta, grad);
}

// Returns ‖g − g_fd‖ / max(‖g‖, ‖g_fd‖) over all parameters, g from ForwardRows and BackwardRows.
double GradientRelativeError(Net& net, const Batch& b, double delta) {
  const int batch = static_cast<int>(b.actions.size());
  Net::Workspace ws = net.MakeWorkspace(batch);
  const Net::Vector& q = net.ForwardRows(b.x, b.actions, ws);
  std::vector<double> grad_q(batch);
  HuberTdLoss<double>({q.data(), static_cast<std::size_t>(q.size())}, b.targets, delta, grad_q);
  std::vector<double> analytic(net.num_parameters());
  net.BackwardRows(grad_q, ws, analytic);

  // Central differences, O(h²) truncation; h = 1e-5 keeps the round-off (≈ ε·L/h ≈ 1e-11) and the
  // truncation error (≈ h²·L''' ≈ 1e-10) far below the 1e-4 bound.
  constexpr double kH = 1e-5;
  double diff2 = 0, analytic2 = 0, numeric2 = 0;
  for (int i = 0; i < net.num_parameters(); ++i) {
    double& p = net.parameters()[i];
    const double saved = p;
    p = saved + kH;
    const double up = Loss(net, b, delta);
    p = saved - kH;
    const double down = Loss(net, b, delta);
    p = saved;
    const double numeric = (up - down) / (2 * kH);
    diff2 += (analytic[i] - numeric) * (analytic[i] - numeric);
    analytic2 += analytic[i] * analytic[i];
    numeric2 += numeric * numeric;
  }
  return std::sqrt(diff2) / std::max(std::sqrt(std::max(analytic2, numeric2)), 1e-300);
}

struct Shape {
  int in;
  std::vector<int> hidden;
  int out;
  int batch;
};

TEST(MlpTest, BackwardMatchesFiniteDifferencesInBothHuberRegions) {
  // Small shapes, and one whose widths and batch leave every kind of remainder in the kernels'
  // blocks (37 and 20 units, 27 outputs, 70 samples).
  const std::vector<Shape> shapes{{5, {8, 8}, 4, 6},
                                  {3, {}, 2, 5},
                                  {4, {7}, 3, 1},
                                  {2, {5, 6, 4}, 5, 9},
                                  {5, {37, 20}, 27, 70}};
  std::mt19937_64 rng(2024);
  for (const Shape& shape : shapes) {
    for (const double delta : {1.0, 0.3}) {
      Net net(shape.in, shape.hidden, shape.out);
      net.InitializeHe(rng);
      // Non-zero biases, so their gradients are tested away from the initial zeros.
      std::normal_distribution<double> normal(0.0, 0.1);
      for (double& p : net.parameters()) p += normal(rng);
      const Batch quadratic = RandomBatch(net, shape.batch, delta, 0.05, 0.9, rng);
      const Batch linear = RandomBatch(net, shape.batch, delta, 1.2, 4.0, rng);
      EXPECT_LT(GradientRelativeError(net, quadratic, delta), 1e-4)
          << "|error| < δ, hidden layers " << shape.hidden.size() << ", δ " << delta;
      EXPECT_LT(GradientRelativeError(net, linear, delta), 1e-4)
          << "|error| > δ, hidden layers " << shape.hidden.size() << ", δ " << delta;
    }
  }
}

TEST(MlpTest, HuberLossValueAndRegions) {
  EXPECT_DOUBLE_EQ(Huber(0.5, 1.0), 0.125);
  EXPECT_DOUBLE_EQ(Huber(-3.0, 1.0), 2.5);
  EXPECT_DOUBLE_EQ(Huber(2.0, 0.5), 0.875);
  const std::vector<double> q{1.0, 2.0};         // Q(s_b, a_b) of two samples
  const std::vector<double> targets{1.5, -1.0};  // errors −0.5 (quadratic) and 3 (linear)
  std::vector<double> grad(2);
  const double loss = HuberTdLoss<double>(q, targets, 1.0, grad);
  EXPECT_DOUBLE_EQ(loss, (0.125 + 2.5) / 2);
  EXPECT_DOUBLE_EQ(grad[0], -0.25);
  EXPECT_DOUBLE_EQ(grad[1], 0.5);
}

TEST(MlpTest, BatchedForwardEqualsPerSampleForward) {
  std::mt19937_64 rng(5);
  Net net(5, {16, 16}, 7);
  net.InitializeHe(rng);
  Matrix x(5, 10);
  std::normal_distribution<double> normal;
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
  Net::Workspace batch_ws = net.MakeWorkspace(10);
  const Matrix q = net.Forward(x, batch_ws);
  Net::Workspace one_ws = net.MakeWorkspace(1);
  for (int i = 0; i < 10; ++i) {
    const Matrix qi = net.Forward(x.col(i), one_ws);
    EXPECT_LT((qi - q.col(i)).norm(), 1e-12 * (1 + q.col(i).norm()));
  }
}

TEST(MlpTest, ForwardRowsAreForwardsOutputsAtTheRows) {
  std::mt19937_64 rng(7);
  for (const Shape& shape : std::vector<Shape>{
           {5, {64, 64}, 27, 64}, {5, {37, 20}, 125, 33}, {3, {}, 2, 5}, {4, {7}, 3, 1}}) {
    Net net(shape.in, shape.hidden, shape.out);
    net.InitializeHe(rng);
    std::normal_distribution<double> normal(0.0, 0.1);
    for (double& p : net.parameters()) p += normal(rng);
    Matrix x(shape.in, shape.batch);
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
    std::uniform_int_distribution<int> pick(0, shape.out - 1);
    std::vector<int> rows(shape.batch);
    for (int& r : rows) r = pick(rng);
    Net::Workspace ws = net.MakeWorkspace(shape.batch);
    const Matrix q = net.Forward(x, ws);
    const Net::Vector q_rows = net.ForwardRows(x, rows, ws);
    for (int b = 0; b < shape.batch; ++b) {
      EXPECT_NEAR(q_rows[b], q(rows[b], b), 1e-12 * (1 + std::abs(q(rows[b], b))))
          << "sample " << b << " of " << shape.batch << ", " << shape.out << " outputs";
    }
  }
}

TEST(MlpTest, ForwardMaxIsTheLargestOutputAndItsLowestIndex) {
  std::mt19937_64 rng(9);
  Net net(3, {20}, 9);
  net.InitializeHe(rng);
  std::normal_distribution<double> normal;
  for (double& p : net.parameters()) p += 0.1 * normal(rng);
  // Output rows 2 and 6 equal, so that some samples have their largest output twice.
  const int in = 20, out = 9;
  const auto w = net.parameters().subspan(3 * in + in, in * out + out);
  for (int k = 0; k <= in; ++k) w[6 + k * out] = w[2 + k * out];
  const int batch = 37;
  Matrix x(3, batch);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
  Net::Workspace ws = net.MakeWorkspace(batch);
  const Matrix q = net.Forward(x, ws);
  std::vector<int> argmax(batch);
  std::vector<double> max(batch);
  net.ForwardMax(x, ws, argmax, max);
  int ties = 0;
  for (int b = 0; b < batch; ++b) {
    Eigen::Index best = 0;
    EXPECT_EQ(max[b], q.col(b).maxCoeff(&best)) << "sample " << b;
    EXPECT_EQ(argmax[b], best) << "sample " << b;
    ties += best == 2 ? 1 : 0;
  }
  EXPECT_GT(ties, 0) << "no sample had the tied outputs as its largest: the tie is untested";
}

// The float network, whose kernels run twice the lanes and other paddings, against the double one
// on the same parameters (the finite differences above check the double one).
TEST(MlpTest, FloatAgreesWithDouble) {
  std::mt19937_64 rng(11);
  const Shape shape{5, {40, 70}, 27, 50};
  Net net(shape.in, shape.hidden, shape.out);
  net.InitializeHe(rng);
  std::normal_distribution<double> normal(0.0, 0.1);
  for (double& p : net.parameters()) p += normal(rng);
  Mlp<float> net_f(shape.in, shape.hidden, shape.out);
  std::copy(net.parameters().begin(), net.parameters().end(), net_f.parameters().begin());

  Matrix x(shape.in, shape.batch);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
  std::uniform_int_distribution<int> pick(0, shape.out - 1);
  std::vector<int> rows(shape.batch);
  for (int& r : rows) r = pick(rng);
  std::vector<double> grad_q(shape.batch);
  for (double& g : grad_q) g = normal(rng);

  Net::Workspace ws = net.MakeWorkspace(shape.batch);
  const Matrix q = net.Forward(x, ws);
  net.ForwardRows(x, rows, ws);
  std::vector<double> gradient(net.num_parameters());
  net.BackwardRows(grad_q, ws, gradient);

  Mlp<float>::Workspace ws_f = net_f.MakeWorkspace(shape.batch);
  const Mlp<float>::Matrix x_f = x.cast<float>();
  const Mlp<float>::Matrix q_f = net_f.Forward(x_f, ws_f);
  net_f.ForwardRows(x_f, rows, ws_f);
  const std::vector<float> grad_q_f(grad_q.begin(), grad_q.end());
  std::vector<float> gradient_f(net.num_parameters());
  net_f.BackwardRows(grad_q_f, ws_f, gradient_f);

  EXPECT_LT((q_f.cast<double>() - q).norm(), 1e-5 * q.norm());
  const Eigen::Map<const Eigen::VectorXd> g(gradient.data(), net.num_parameters());
  const Eigen::Map<const Eigen::VectorXf> g_f(gradient_f.data(), net.num_parameters());
  EXPECT_LT((g_f.cast<double>() - g).norm(), 1e-5 * g.norm());
}

TEST(MlpTest, ParameterLayoutAndHeInitialisation) {
  Net net(200, {300}, 10);
  EXPECT_EQ(net.num_parameters(), 200 * 300 + 300 + 300 * 10 + 10);
  EXPECT_EQ(net.MultiplyAddsPerSample(), 200 * 300 + 300 * 10);
  std::mt19937_64 rng(1);
  net.InitializeHe(rng);
  // First layer: 60 000 weights ~ N(0, 2/200); the sample variance is within 3 % (its standard
  // error is sqrt(2/60000) ≈ 0.6 %). Its 300 biases are zero.
  const auto p = net.parameters();
  double sum = 0, sum2 = 0;
  for (int i = 0; i < 200 * 300; ++i) {
    sum += p[i];
    sum2 += p[i] * p[i];
  }
  const double n = 200 * 300;
  EXPECT_NEAR(sum2 / n - (sum / n) * (sum / n), 2.0 / 200, 0.03 * 2.0 / 200);
  for (int i = 200 * 300; i < 200 * 300 + 300; ++i) EXPECT_EQ(p[i], 0.0);
  // Second layer's weights ~ N(0, 2/300).
  double sum2_out = 0;
  for (int i = 200 * 300 + 300; i < 200 * 300 + 300 + 3000; ++i) sum2_out += p[i] * p[i];
  EXPECT_NEAR(sum2_out / 3000, 2.0 / 300, 0.1 * 2.0 / 300);
  // The same seed gives the same network.
  Net again(200, {300}, 10);
  std::mt19937_64 rng_again(1);
  again.InitializeHe(rng_again);
  EXPECT_TRUE(std::equal(p.begin(), p.end(), again.parameters().begin()));
}

}  // namespace
}  // namespace agent
