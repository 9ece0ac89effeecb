// Networks, Adam, initialisation, the squashed-Gaussian head, observation scaling and the RNG.
#include <gtest/gtest.h>

#include <cmath>

#include "hybrid_policy.hpp"
#include "nn/adam.hpp"
#include "nn/mlp.hpp"
#include "obs_normalizer.hpp"
#include "rng.hpp"

namespace lc::agent {
namespace {

TEST(Adam, MatchesTorchOptimAdam) {
  // Values printed by torch 1.13 torch.optim.Adam(lr=0.1, eps=1e-8) in float64 for these gradients.
  nn::Vector<double> p(3);
  p << 1.0, -2.0, 0.5;
  nn::Adam<double> adam(3, 0.1, 0.9, 0.999, 1e-8);
  const double grads[3][3] = {{0.5, -1.0, 0.0}, {0.25, 2.0, -3.0}, {-1.0, 0.5, 1e-3}};
  const double expected[3][3] = {{0.900000002, -1.900000001, 0.5},
                                 {0.8067820404774624, -1.9366103534720749, 0.5744136820059964},
                                 {0.8274177428854115, -1.9781754731467738, 0.6319143661705848}};
  for (int s = 0; s < 3; ++s) {
    nn::Vector<double> g(3);
    g << grads[s][0], grads[s][1], grads[s][2];
    adam.step(p, g);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p(i), expected[s][i], 1e-12) << "step " << s << " entry " << i;
  }
  EXPECT_EQ(adam.step_count(), 3u);
}

TEST(Adam, FirstStepByHand) {
  // Step 1: m = (1-b1) g, v = (1-b2) g^2, bias-corrected to g and g^2: p -= lr g / (|g| + eps).
  nn::Vector<double> p(2), g(2);
  p << 0.0, 3.0;
  g << 4.0, -1e-9;
  nn::Adam<double> adam(2, 0.01, 0.9, 0.999, 1e-8);
  adam.step(p, g);
  EXPECT_NEAR(p(0), -0.01 * 4.0 / (4.0 + 1e-8), 1e-15);
  EXPECT_NEAR(p(1), 3.0 + 0.01 * 1e-9 / (1e-9 + 1e-8), 1e-13);
  EXPECT_NEAR(adam.first_moment()(0), 0.4, 1e-15);
  EXPECT_NEAR(adam.second_moment()(0), 0.016, 1e-15);
}

TEST(Mlp, PytorchDefaultInitBounds) {
  nn::Mlp<float> net({10, 256, 3});
  Rng rng(1);
  net.init_pytorch_default(rng);
  for (int l = 0; l < 2; ++l) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(net.sizes()[l]));
    const auto w = net.weight(l);
    EXPECT_LE(w.cwiseAbs().maxCoeff(), bound);
    EXPECT_LE(net.bias(l).cwiseAbs().maxCoeff(), bound);
    // U(-a, a): variance a^2 / 3.
    const double var = static_cast<double>(w.array().square().mean());
    EXPECT_NEAR(var, bound * bound / 3, 0.1 * bound * bound / 3) << "layer " << l;
  }
}

TEST(Mlp, ForwardMatchesNaiveLoops) {
  nn::Mlp<double> net({3, 4, 2});
  Rng rng(4);
  net.init_pytorch_default(rng);
  nn::Matrix<double> x(3, 5);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 3; ++i) x(i, j) = rng.uniform(-2, 2);
  nn::MlpWorkspace<double> ws;
  ws.resize(net.sizes(), 5);
  net.forward(x, ws);
  for (int j = 0; j < 5; ++j) {
    double h[4];
    for (int r = 0; r < 4; ++r) {
      double z = net.bias(0)(r);
      for (int i = 0; i < 3; ++i) z += net.weight(0)(r, i) * x(i, j);
      h[r] = z > 0 ? z : 0;
    }
    for (int o = 0; o < 2; ++o) {
      double z = net.bias(1)(o);
      for (int r = 0; r < 4; ++r) z += net.weight(1)(o, r) * h[r];
      EXPECT_NEAR(ws.output()(o, j), z, 1e-12);
    }
  }
}

TEST(Mlp, InputRowGradientMatchesFiniteDifference) {
  nn::Mlp<double> net({4, 6, 5, 2});
  Rng rng(8);
  net.init_pytorch_default(rng);
  nn::Matrix<double> x(4, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) x(i, j) = rng.uniform(-1, 1);
  nn::Matrix<double> weights(2, 3);  // loss = sum(weights .* output)
  weights << 0.3, -1.2, 0.7, 2.0, 0.1, -0.4;
  nn::MlpWorkspace<double> ws;
  ws.resize(net.sizes(), 3);
  auto loss = [&] {
    net.forward(x, ws);
    return (ws.output().array() * weights.array()).sum();
  };
  loss();
  ws.output_grad() = weights;
  nn::RowArray<double> grad(3);
  net.backward_input_row(ws, 2, grad);
  for (int j = 0; j < 3; ++j) {
    const double saved = x(2, j);
    x(2, j) = saved + 1e-6;
    const double up = loss();
    x(2, j) = saved - 1e-6;
    const double down = loss();
    x(2, j) = saved;
    EXPECT_NEAR(grad(j), (up - down) / 2e-6, 1e-7);
  }
}

TEST(SquashedGaussian, LogProbMatchesClosedFormDensity) {
  HeadConstants heads;  // k = 7.4, b = -2.4, log k included
  for (double mu : {-1.3, 0.0, 0.8}) {
    for (double log_std : {-1.0, 0.2}) {
      for (double eps : {-1.5, 0.3, 2.0}) {
        const double sigma = std::exp(log_std);
        const double u = mu + sigma * eps;
        const double a = heads.accel_bias + heads.accel_scale * std::tanh(u);
        const double y = (a - heads.accel_bias) / heads.accel_scale;
        const double x = 0.5 * std::log((1 + y) / (1 - y));
        const double density = std::exp(-0.5 * std::pow((x - mu) / sigma, 2)) / (sigma * std::sqrt(2 * M_PI)) /
                               (heads.accel_scale * (1 - y * y));
        EXPECT_NEAR(squashed_gaussian_logp(eps, log_std, u, heads), std::log(density), 1e-9);
      }
    }
  }
}

TEST(SquashedGaussian, DensityIntegratesToOneOverTheAccelerationRange) {
  HeadConstants heads;
  const double mu = 0.4, log_std = -0.3, sigma = std::exp(log_std);
  const int n = 200000;
  const double lo = heads.accel_bias - heads.accel_scale, hi = heads.accel_bias + heads.accel_scale;
  double integral = 0.0;
  for (int i = 0; i < n; ++i) {
    const double a = lo + (hi - lo) * (i + 0.5) / n;
    const double u = std::atanh((a - heads.accel_bias) / heads.accel_scale);
    integral += std::exp(squashed_gaussian_logp((u - mu) / sigma, log_std, u, heads)) * (hi - lo) / n;
  }
  EXPECT_NEAR(integral, 1.0, 1e-4);
}

TEST(HybridHeads, DeterministicActionAndMask) {
  HeadConstants heads;
  Rng rng(1);
  Eigen::Vector4d out(0.5, 1.0, 0.2, 1.4);  // change preferred
  auto a = act_from_output<double>(out, true, true, heads, rng);
  EXPECT_NEAR(a.accel_mps2, -2.4 + 7.4 * std::tanh(0.5), 1e-12);
  EXPECT_EQ(a.lane_change, 1);
  EXPECT_EQ(act_from_output<double>(out, false, true, heads, rng).lane_change, 0);
  int changes = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto s = act_from_output<double>(out, true, false, heads, rng);
    EXPECT_GE(s.accel_mps2, -9.8);
    EXPECT_LE(s.accel_mps2, 5.0);
    changes += s.lane_change;
    EXPECT_EQ(act_from_output<double>(out, false, false, heads, rng).lane_change, 0);
  }
  const double p1 = 1 / (1 + std::exp(0.2 - 1.4));
  EXPECT_NEAR(changes / 2000.0, p1, 0.04);
}

TEST(ObsNormalizer, MapsBoundsToPlusMinusOneAndCanBeOff) {
  ObsNormalizer on({0, -9.8}, {200, 5.0}, true);
  EXPECT_DOUBLE_EQ(on.apply(0, 0.0), -1.0);
  EXPECT_DOUBLE_EQ(on.apply(0, 200.0), 1.0);
  EXPECT_NEAR(on.apply(1, -2.4), 0.0, 1e-12);
  ObsNormalizer off({0, -9.8}, {200, 5.0}, false);
  EXPECT_DOUBLE_EQ(off.apply(0, 123.0), 123.0);
  EXPECT_THROW(ObsNormalizer({0}, {0}, true), std::invalid_argument);
  EXPECT_THROW(ObsNormalizer({0, 1}, {1}, true), std::invalid_argument);
}

TEST(Rng, SameSeedSameStreamAndStateRestores) {
  Rng a(42), b(42), c(43);
  EXPECT_EQ(a.next_u64(), b.next_u64());
  EXPECT_NE(a.next_u64(), c.next_u64());
  const auto saved = a.state();
  const double x = a.uniform01();
  a.set_state(saved);
  EXPECT_EQ(a.uniform01(), x);
  double sum = 0, sum_sq = 0;
  const int n = 100000;
  for (int i = 0; i < n / 2; ++i) {
    for (double z : a.normal_pair()) {
      sum += z;
      sum_sq += z * z;
    }
  }
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  EXPECT_NEAR(sum_sq / n, 1.0, 0.02);
}

}  // namespace
}  // namespace lc::agent
