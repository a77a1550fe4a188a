// The network core of the RL engine: gradients against central finite differences (in
// double), PyTorch-like initialisation, Adam against hand-computed steps, the squashed
// Gaussian head (log-probability, normalisation, gradients), and bit-exact
// (de)serialisation with rejection of damaged blobs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "rl/nn.h"
#include "rl/nn_adam.h"
#include "rl/nn_serialize.h"
#include "rl/nn_squashed_gaussian.h"
#include "rl/rng.h"

namespace fes::rl {
namespace {

using MatrixD = MatrixX<double>;
using VectorD = VectorX<double>;

MatrixD randomMatrix(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng,
                     double scale = 1.0) {
  MatrixD m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = scale * (2.0 * uniform01(rng) - 1.0);
  return m;
}

// |a - f| / max(|a| + |f|, floor): a relative error that tolerates exact zeros
double relativeError(double analytic, double numeric, double floor = 1e-8) {
  return std::abs(analytic - numeric) / std::max(std::abs(analytic) + std::abs(numeric), floor);
}

// L = sum(C .* net(x)); dL/d(output) = C.
double weightedOutput(const Mlp<double>& net, MlpWorkspace<double>& ws, const MatrixD& x,
                      const MatrixD& c) {
  ws.input().leftCols(x.cols()) = x;
  net.forward(ws, x.cols());
  return ws.output(x.cols()).cwiseProduct(c).sum();
}

struct GradCheckResult {
  double max_param_error = 0.0, max_input_error = 0.0;
  Eigen::Index params_checked = 0;
};

// Analytic gradients (weights, biases, inputs) against central differences.
GradCheckResult gradCheck(Mlp<double>& net, const MatrixD& x, const MatrixD& c) {
  const double h = 1e-6;
  MlpWorkspace<double> ws(net, x.cols());
  weightedOutput(net, ws, x, c);
  ws.outputGrad().leftCols(x.cols()) = c;
  VectorD grad = VectorD::Zero(net.numParams());
  net.backward(ws, x.cols(), &grad, false, true);
  const MatrixD input_grad = ws.inputGrad().leftCols(x.cols());
  GradCheckResult result;
  for (Eigen::Index k = 0; k < net.numParams(); ++k) {
    const double saved = net.params()(k);
    net.params()(k) = saved + h;
    const double plus = weightedOutput(net, ws, x, c);
    net.params()(k) = saved - h;
    const double minus = weightedOutput(net, ws, x, c);
    net.params()(k) = saved;
    result.max_param_error =
        std::max(result.max_param_error, relativeError(grad(k), (plus - minus) / (2 * h)));
    ++result.params_checked;
  }
  MatrixD xp = x;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    xp.data()[k] = x.data()[k] + h;
    const double plus = weightedOutput(net, ws, xp, c);
    xp.data()[k] = x.data()[k] - h;
    const double minus = weightedOutput(net, ws, xp, c);
    xp.data()[k] = x.data()[k];
    result.max_input_error = std::max(
        result.max_input_error, relativeError(input_grad.data()[k], (plus - minus) / (2 * h)));
  }
  return result;
}

// One dense layer whose pre-activations stay at least `margin` away from 0, so a finite
// difference never straddles the ReLU kink.
void singleLayerCheck(Activation activation) {
  std::mt19937_64 rng(7);
  Mlp<double> net({4, 6}, {activation});
  net.initPyTorchDefault(rng);
  MatrixD x = randomMatrix(4, 5, rng);
  for (int attempt = 0; attempt < 100; ++attempt) {
    const MatrixD z = (net.weight(0) * x).colwise() + VectorD(net.bias(0));
    if (z.cwiseAbs().minCoeff() > 1e-3) break;
    x = randomMatrix(4, 5, rng);
  }
  const MatrixD c = randomMatrix(6, 5, rng);
  const GradCheckResult r = gradCheck(net, x, c);
  EXPECT_EQ(r.params_checked, 6 * 4 + 6);
  EXPECT_LT(r.max_param_error, 1e-4);
  EXPECT_LT(r.max_input_error, 1e-4);
}

TEST(NnGradient, DenseReluMatchesFiniteDifferences) { singleLayerCheck(Activation::relu); }
TEST(NnGradient, DenseSigmoidMatchesFiniteDifferences) { singleLayerCheck(Activation::sigmoid); }
TEST(NnGradient, DenseIdentityMatchesFiniteDifferences) { singleLayerCheck(Activation::identity); }

TEST(NnGradient, TwoHiddenLayerMlpMatchesFiniteDifferences) {
  // the actor/critic shape, smaller: 5 -> 16 -> 16 -> 3, ReLU, ReLU, identity; a batch of
  // 4 keeps the chance of a pre-activation within h of a kink negligible (the seed is
  // fixed, so the check is deterministic)
  for (const Activation out : {Activation::identity, Activation::sigmoid}) {
    std::mt19937_64 rng(11);
    Mlp<double> net({5, 16, 16, 3}, {Activation::relu, Activation::relu, out});
    net.initPyTorchDefault(rng);
    const MatrixD x = randomMatrix(5, 4, rng, 2.0);
    const MatrixD c = randomMatrix(3, 4, rng);
    const GradCheckResult r = gradCheck(net, x, c);
    EXPECT_EQ(r.params_checked, (5 * 16 + 16) + (16 * 16 + 16) + (16 * 3 + 3));
    EXPECT_LT(r.max_param_error, 1e-4);
    EXPECT_LT(r.max_input_error, 1e-4);
  }
}

// An input scale is the same network on pre-scaled inputs (to the bit), and its input
// gradient is with respect to the unscaled input (central differences).
TEST(NnGradient, InputScaleIsThePrescaledNetworkAndItsGradientsMatch) {
  std::mt19937_64 rng(13);
  Mlp<double> plain({5, 16, 16, 3}, {Activation::relu, Activation::relu, Activation::identity});
  plain.initPyTorchDefault(rng);
  Mlp<double> scaled = plain;
  VectorD scale(5);
  scale << 1.0, 0.5, 0.2, 3.0, 1.0;
  scaled.setInputScale(scale);
  const MatrixD x = randomMatrix(5, 4, rng, 2.0);
  const MatrixD c = randomMatrix(3, 4, rng);
  const GradCheckResult r = gradCheck(scaled, x, c);
  EXPECT_LT(r.max_param_error, 1e-4);
  EXPECT_LT(r.max_input_error, 1e-4);

  MlpWorkspace<double> ws_plain(plain, 4), ws_scaled(scaled, 4);
  const MatrixD prescaled = scale.asDiagonal() * x;
  EXPECT_EQ(weightedOutput(plain, ws_plain, prescaled, c), weightedOutput(scaled, ws_scaled, x, c));
  EXPECT_EQ(ws_scaled.input().leftCols(4), x);  // the caller's input is left as written
  ws_plain.outputGrad().leftCols(4) = c;
  ws_scaled.outputGrad().leftCols(4) = c;
  VectorD g_plain = VectorD::Zero(plain.numParams()), g_scaled = g_plain;
  plain.backward(ws_plain, 4, &g_plain, false, true);
  scaled.backward(ws_scaled, 4, &g_scaled, false, true);
  EXPECT_EQ(g_plain, g_scaled);
  const MatrixD chain = scale.asDiagonal() * ws_plain.inputGrad().leftCols(4);
  EXPECT_EQ(ws_scaled.inputGrad().leftCols(4), chain);

  EXPECT_THROW(scaled.setInputScale(VectorD::Ones(4)), std::invalid_argument);
  scaled.setInputScale({});  // cleared: the plain network again
  EXPECT_EQ(weightedOutput(scaled, ws_scaled, prescaled, c),
            weightedOutput(plain, ws_plain, prescaled, c));
}

TEST(NnGradient, AccumulateAddsToTheGradient) {
  std::mt19937_64 rng(3);
  Mlp<double> net({3, 8, 2}, {Activation::relu, Activation::identity});
  net.initPyTorchDefault(rng);
  MlpWorkspace<double> ws(net, 6);
  const MatrixD x = randomMatrix(3, 6, rng), c = randomMatrix(2, 6, rng);
  VectorD once = VectorD::Zero(net.numParams());
  weightedOutput(net, ws, x, c);
  ws.outputGrad().leftCols(6) = c;
  net.backward(ws, 6, &once, false, false);
  VectorD twice = once;
  weightedOutput(net, ws, x, c);
  ws.outputGrad().leftCols(6) = c;
  net.backward(ws, 6, &twice, true, false);
  EXPECT_LT((twice - 2.0 * once).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(NnWorkspace, WrongShapeOrBatchIsRefused) {
  Mlp<float> net({3, 8, 2}, {Activation::relu, Activation::identity});
  Mlp<float> other({4, 8, 2}, {Activation::relu, Activation::identity});
  MlpWorkspace<float> ws(net, 4), foreign(other, 4);
  EXPECT_NO_THROW(net.forward(ws, 4));
  EXPECT_THROW(net.forward(ws, 5), std::length_error);
  EXPECT_THROW(net.forward(ws, 0), std::length_error);
  EXPECT_THROW(net.forward(foreign, 1), std::length_error);
  EXPECT_THROW(net.backward(ws, 4, nullptr, false, true, 3), std::out_of_range);
}

TEST(NnInit, PyTorchDefaultBoundsAndSeeding) {
  Mlp<float> a({64, 64, 1}, {Activation::relu, Activation::identity});
  Mlp<float> b = a, c = a;
  std::mt19937_64 r1(42), r2(42), r3(43);
  a.initPyTorchDefault(r1);
  b.initPyTorchDefault(r2);
  c.initPyTorchDefault(r3);
  // same seed: bit-identical; another seed: different
  EXPECT_EQ(std::memcmp(a.params().data(), b.params().data(), sizeof(float) * a.numParams()), 0);
  EXPECT_NE(std::memcmp(a.params().data(), c.params().data(), sizeof(float) * a.numParams()), 0);
  // U(-1/sqrt(fan_in), 1/sqrt(fan_in)): bound 1/8, variance bound^2 / 3
  const float bound = 1.0f / 8.0f;
  EXPECT_LE(a.weight(0).cwiseAbs().maxCoeff(), bound);
  EXPECT_LE(a.bias(0).cwiseAbs().maxCoeff(), bound);
  EXPECT_GT(a.weight(0).cwiseAbs().maxCoeff(), 0.99f * bound);
  const double var = static_cast<double>(a.weight(0).squaredNorm()) / 4096.0;
  EXPECT_NEAR(var, bound * bound / 3.0, 0.1 * bound * bound / 3.0);
  EXPECT_NEAR(static_cast<double>(a.weight(0).mean()), 0.0, 0.01);
}

TEST(NnAdam, MatchesHandComputedFirstAndSecondStep) {
  // lr 0.1, beta1 0.9, beta2 0.999, eps 1e-8; p0 = (1, -0.5, 2)
  // step 1, g = (0.5, -1, 0): m = 0.1 g, v = 0.001 g^2; bias-corrected m^ = g, sqrt(v^) = |g|
  //   p1 = p0 - 0.1 g / (|g| + 1e-8) = (0.900000002, -0.400000001, 2)
  // step 2, g = (-0.25, 2, 1): m = (0.02, 0.11, 0.1), v = (0.00031225, 0.004999, 0.001)
  //   p2 = p1 - (0.1 / 0.19) m / (sqrt(v) / sqrt(0.001999) + 1e-8)
  //      = (0.8733662987078463, -0.43661035347207483, 1.925586318695407)  (torch agrees)
  Adam<double> adam(3, AdamOptions{0.1});
  VectorD p(3);
  p << 1.0, -0.5, 2.0;
  VectorD g(3);
  g << 0.5, -1.0, 0.0;
  adam.step(p, g);
  EXPECT_NEAR(p(0), 0.900000002, 1e-15);
  EXPECT_NEAR(p(1), -0.400000001, 1e-15);
  EXPECT_EQ(p(2), 2.0);
  EXPECT_NEAR(adam.firstMoment()(1), -0.1, 1e-15);
  EXPECT_NEAR(adam.secondMoment()(1), 0.001, 1e-15);
  g << -0.25, 2.0, 1.0;
  adam.step(p, g);
  EXPECT_NEAR(p(0), 0.8733662987078463, 1e-14);
  EXPECT_NEAR(p(1), -0.43661035347207483, 1e-14);
  EXPECT_NEAR(p(2), 1.925586318695407, 1e-14);
  EXPECT_NEAR(adam.secondMoment()(0), 0.00031225, 1e-15);
  EXPECT_EQ(adam.steps(), 2);
}

TEST(NnAdam, FloatFollowsDouble) {
  Adam<float> af(2, AdamOptions{3e-4});
  Adam<double> ad(2, AdamOptions{3e-4});
  VectorX<float> pf = VectorX<float>::Constant(2, 0.5f);
  VectorD pd = VectorD::Constant(2, 0.5);
  for (int k = 0; k < 100; ++k) {
    const double g0 = std::sin(0.3 * k), g1 = 0.01 * std::cos(0.7 * k);
    VectorX<float> gf(2);
    gf << static_cast<float>(g0), static_cast<float>(g1);
    VectorD gd(2);
    gd << g0, g1;
    af.step(pf, gf);
    ad.step(pd, gd);
  }
  EXPECT_NEAR(static_cast<double>(pf(0)), pd(0), 1e-6);
  EXPECT_NEAR(static_cast<double>(pf(1)), pd(1), 1e-6);
}

// ---- squashed Gaussian head ----------------------------------------------------------

double logPiOf(double mu, double log_std, double eps) {
  MatrixD out(2, 1), noise(1, 1), action(1, 1), sn(1, 1), scratch(1, 1);
  out << mu, log_std;
  noise << eps;
  double lp = 0.0;
  squashedGaussianSample<double>(out, noise, LogStdRange{}, action, sn, &lp, scratch);
  return lp;
}

TEST(SquashedGaussian, LogProbMatchesDirectFormula) {
  // log pi(a) = log N(u; mu, sigma) - log(a (1 - a)), a = sigmoid(u)
  for (const double mu : {-1.5, 0.0, 0.8}) {
    for (const double log_std : {-2.0, -0.5, 0.7}) {
      for (const double eps : {-1.3, 0.0, 0.4, 2.2}) {
        const double sigma = std::exp(log_std), u = mu + sigma * eps;
        const double a = 1.0 / (1.0 + std::exp(-u));
        const double direct =
            -0.5 * eps * eps - std::log(sigma) - 0.5 * std::log(2 * M_PI) - std::log(a * (1.0 - a));
        EXPECT_NEAR(logPiOf(mu, log_std, eps), direct, 1e-12);
      }
    }
  }
}

TEST(SquashedGaussian, DensityOfTheActionIntegratesToOne) {
  // the density of a = sigmoid(u), u ~ N(mu, sigma), over a in (0, 1), midpoint rule
  for (const auto& [mu, log_std] :
       std::vector<std::pair<double, double>>{{0.0, 0.0}, {1.5, -1.2}, {-2.0, 0.5}, {0.3, -3.0}}) {
    const int cells = 400000;
    double integral = 0.0;
    const double sigma = std::exp(log_std);
    for (int k = 0; k < cells; ++k) {
      const double a = (k + 0.5) / cells;
      const double eps = (std::log(a / (1.0 - a)) - mu) / sigma;
      integral += std::exp(logPiOf(mu, log_std, eps)) / cells;
    }
    EXPECT_NEAR(integral, 1.0, 1e-3) << "mu " << mu << " log_std " << log_std;
  }
}

TEST(SquashedGaussian, StableWhenTheActionSaturatesInFloat) {
  // a = sigmoid(+-40) rounds to 1 or 0 in float; log(a (1 - a)) would be -inf, the stable
  // form stays finite and agrees with the double computation
  for (const float u : {-40.0f, -17.0f, 17.0f, 40.0f}) {
    MatrixX<float> out(2, 1), noise(1, 1), action(1, 1), sn(1, 1), scratch(1, 1);
    out << u, -20.0f;  // sigma = exp(-20): u = mu
    noise << 0.0f;
    float lp = 0.0f;
    squashedGaussianSample<float>(out, noise, LogStdRange{}, action, sn, &lp, scratch);
    ASSERT_TRUE(std::isfinite(lp)) << u;
    const double expected = logPiOf(static_cast<double>(u), -20.0, 0.0);
    EXPECT_NEAR(static_cast<double>(lp), expected, 1e-5 * std::abs(expected));
  }
}

TEST(SquashedGaussian, GradientsMatchFiniteDifferences) {
  // L = sum_b c_b log pi_b + sum D .* a, fixed eps; the third log std is clamped at the
  // upper bound (2.0): no gradient reaches it
  const int n = 2, batch = 3;
  std::mt19937_64 rng(5);
  MatrixD out = randomMatrix(2 * n, batch, rng);
  out(n + 1, 2) = 2.5;
  const MatrixD noise = randomMatrix(n, batch, rng, 1.5);
  const MatrixD d_action = randomMatrix(n, batch, rng);
  const VectorD c = randomMatrix(batch, 1, rng);
  auto loss = [&](const MatrixD& o) {
    MatrixD a(n, batch), sn(n, batch), scratch(n, batch);
    VectorD lp(batch);
    squashedGaussianSample<double>(o, noise, LogStdRange{}, a, sn, lp.data(), scratch);
    return c.dot(lp) + a.cwiseProduct(d_action).sum();
  };
  MatrixD a(n, batch), sn(n, batch), grad(2 * n, batch), scratch(n, batch);
  VectorD lp(batch);
  squashedGaussianSample<double>(out, noise, LogStdRange{}, a, sn, lp.data(), scratch);
  squashedGaussianBackward<double>(out, a, sn, c.data(), d_action, LogStdRange{}, grad);
  const double h = 1e-6;
  for (Eigen::Index k = 0; k < out.size(); ++k) {
    MatrixD op = out, om = out;
    op.data()[k] += h;
    om.data()[k] -= h;
    const double numeric = (loss(op) - loss(om)) / (2 * h);
    EXPECT_LT(relativeError(grad.data()[k], numeric), 1e-6) << k;
  }
  EXPECT_EQ(grad(n + 1, 2), 0.0);
}

// ---- serialisation -------------------------------------------------------------------

TEST(NnSerialize, MlpRoundTripIsBitExact) {
  std::mt19937_64 rng(9);
  Mlp<float> net({5, 64, 64, 4}, {Activation::relu, Activation::relu, Activation::sigmoid});
  net.initPyTorchDefault(rng);
  const std::string blob = net.serialize();
  auto loaded = Mlp<float>::deserialize(blob);
  ASSERT_TRUE(loaded) << loaded.error();
  ASSERT_TRUE(loaded->sameShape(net));
  EXPECT_EQ(
      std::memcmp(loaded->params().data(), net.params().data(), sizeof(float) * net.numParams()),
      0);
  MlpWorkspace<float> w1(net, 8), w2(loaded.value(), 8);
  for (Eigen::Index k = 0; k < w1.input().size(); ++k) {
    w1.input().data()[k] = static_cast<float>(standardNormal(rng));
  }
  w2.input() = w1.input();
  net.forward(w1, 8);
  loaded->forward(w2, 8);
  EXPECT_EQ(std::memcmp(w1.output(8).data(), w2.output(8).data(), sizeof(float) * 4 * 8), 0);
  // re-serialising gives the same bytes
  EXPECT_EQ(loaded->serialize(), blob);
}

TEST(NnSerialize, DamagedBlobsAreRejected) {
  std::mt19937_64 rng(9);
  Mlp<double> net({3, 8, 1}, {Activation::relu, Activation::identity});
  net.initPyTorchDefault(rng);
  const std::string blob = net.serialize();
  for (const std::size_t keep : {std::size_t{0}, std::size_t{7}, std::size_t{20}, blob.size() / 2,
                                 blob.size() - 9, blob.size() - 1}) {
    EXPECT_FALSE(Mlp<double>::deserialize(blob.substr(0, keep))) << "kept " << keep;
  }
  EXPECT_FALSE(Mlp<double>::deserialize(blob + "x"));  // padded
  std::string flipped = blob;
  flipped[blob.size() / 2] = static_cast<char>(flipped[blob.size() / 2] ^ 0x10);
  const auto corrupt = Mlp<double>::deserialize(flipped);
  ASSERT_FALSE(corrupt);
  EXPECT_NE(corrupt.error().find("checksum"), std::string::npos) << corrupt.error();
  // a float network is not a double network
  Mlp<float> single({3, 8, 1}, {Activation::relu, Activation::identity});
  EXPECT_FALSE(Mlp<double>::deserialize(single.serialize()));
  // another tag
  const auto other = openBlob(sealBlob("something.else", 1, "payload"), "fescycle.rl.mlp", 1);
  EXPECT_FALSE(other);
}

TEST(NnSerialize, StreamsCarryConsecutiveBlobs) {
  std::mt19937_64 rng(1);
  Mlp<float> a({2, 4, 1}, {Activation::relu, Activation::identity});
  Mlp<float> b({3, 5, 2}, {Activation::sigmoid, Activation::identity});
  a.initPyTorchDefault(rng);
  b.initPyTorchDefault(rng);
  std::stringstream stream;
  ASSERT_TRUE(writeBlob(stream, a.serialize()));
  ASSERT_TRUE(writeBlob(stream, b.serialize()));
  auto first = readBlob(stream);
  auto second = readBlob(stream);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first.value(), a.serialize());
  EXPECT_EQ(second.value(), b.serialize());
  EXPECT_FALSE(readBlob(stream));  // nothing left
}

}  // namespace
}  // namespace fes::rl
