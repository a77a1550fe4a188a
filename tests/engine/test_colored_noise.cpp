// Colored exploration noise (rl/colored_noise.h): unit marginal variance, zero mean, the
// spectral slope it is asked for, and the same sequence from the same generator state.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "rl/colored_noise.h"

namespace fes::rl {
namespace {

constexpr int kLength = 100;      // one training episode
constexpr int kSequences = 4000;  // enough for ~2 % on the variance

struct Moments {
  double mean = 0.0, variance = 0.0, lag1 = 0.0;
};

Moments moments(double exponent) {
  std::mt19937_64 rng(7);
  double sum = 0.0, sum2 = 0.0, cross = 0.0;
  double count = 0, pairs = 0;
  for (int s = 0; s < kSequences; ++s) {
    const std::vector<double> x = coloredNoise(exponent, kLength, rng);
    for (int t = 0; t < kLength; ++t) {
      sum += x[t];
      sum2 += x[t] * x[t];
      ++count;
      if (t > 0) {
        cross += x[t] * x[t - 1];
        ++pairs;
      }
    }
  }
  Moments m;
  m.mean = sum / count;
  m.variance = sum2 / count - m.mean * m.mean;
  m.lag1 = (cross / pairs) / m.variance;
  return m;
}

// Least-squares slope of log power against log frequency over the sequence's own DFT,
// averaged over many sequences (frequencies 2/n ... 1/4: away from the clamped lowest
// bin and from the Nyquist end).
double spectralSlope(double exponent) {
  std::mt19937_64 rng(11);
  std::vector<double> power(kLength / 2 + 1, 0.0);
  for (int s = 0; s < 1000; ++s) {
    const std::vector<double> x = coloredNoise(exponent, kLength, rng);
    for (int k = 1; k <= kLength / 2; ++k) {
      std::complex<double> c{};
      for (int t = 0; t < kLength; ++t) {
        c += x[t] * std::polar(1.0, -2.0 * std::numbers::pi * k * t / kLength);
      }
      power[k] += std::norm(c);
    }
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (int k = 2; k <= kLength / 4; ++k) {
    const double lx = std::log(static_cast<double>(k)), ly = std::log(power[k]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

TEST(ColoredNoise, UnitVarianceAndZeroMeanForEveryExponent) {
  for (double exponent : {0.0, 1.0, 2.0}) {
    const Moments m = moments(exponent);
    EXPECT_NEAR(m.mean, 0.0, 0.05) << "exponent " << exponent;
    // a red sequence is nearly one random offset, so its mean over many sequences is
    // noisier; the variance is exact by construction (sampling error ~2 %)
    EXPECT_NEAR(m.variance, 1.0, 0.05) << "exponent " << exponent;
  }
}

TEST(ColoredNoise, CorrelationGrowsWithTheExponent) {
  const double white = moments(0.0).lag1, pink = moments(1.0).lag1, red = moments(2.0).lag1;
  EXPECT_NEAR(white, 0.0, 0.02);  // independent steps
  EXPECT_GT(pink, 0.3);
  EXPECT_GT(red, 0.9);  // nearly a random walk from step to step
  EXPECT_LT(white, pink);
  EXPECT_LT(pink, red);
}

TEST(ColoredNoise, SpectrumFallsAsOneOverFToTheExponent) {
  for (double exponent : {0.0, 1.0, 2.0}) {
    EXPECT_NEAR(spectralSlope(exponent), -exponent, 0.15) << "exponent " << exponent;
  }
}

TEST(ColoredNoise, SameGeneratorStateSameSequence) {
  std::mt19937_64 a(3), b(3);
  EXPECT_EQ(coloredNoise(2.0, kLength, a), coloredNoise(2.0, kLength, b));
  EXPECT_NE(coloredNoise(2.0, kLength, a), coloredNoise(2.0, kLength, b = std::mt19937_64(4)));
}

TEST(ColoredNoise, RefusesBadArguments) {
  std::mt19937_64 rng(1);
  EXPECT_THROW(coloredNoise(1.0, 0, rng), std::invalid_argument);
  EXPECT_THROW(coloredNoise(-0.5, 10, rng), std::invalid_argument);
  EXPECT_THROW(coloredNoise(3.5, 10, rng), std::invalid_argument);
  EXPECT_THROW(coloredNoise(NAN, 10, rng), std::invalid_argument);
  EXPECT_EQ(coloredNoise(1.0, 1, rng).size(), 1u);
  EXPECT_EQ(coloredNoise(1.0, 7, rng).size(), 7u);  // odd length
}

}  // namespace
}  // namespace fes::rl
