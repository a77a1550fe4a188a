#include "rl/colored_noise.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "rl/rng.h"

namespace fes::rl {

std::vector<double> coloredNoise(double exponent, int length, std::mt19937_64& rng) {
  if (length < 1) throw std::invalid_argument("coloredNoise: length must be at least 1");
  if (!(exponent >= 0.0 && exponent <= 3.0)) {
    throw std::invalid_argument("coloredNoise: exponent must be in [0, 3]");
  }
  if (length == 1) return {standardNormal(rng)};  // a single sample has no spectrum to shape
  const int n = length;
  const int bins = n / 2 + 1;  // frequencies k / n, k = 0 .. n/2
  // for even n the last bin is the Nyquist frequency: real, and it enters the series once
  const auto nyquist = [&](int k) { return n % 2 == 0 && k == bins - 1; };
  std::vector<double> scale(bins);
  for (int k = 0; k < bins; ++k) {
    const double f = std::max(k, 1) / static_cast<double>(n);
    scale[k] = std::pow(f, -0.5 * exponent);
  }
  // exact standard deviation of the inverse transform below: the zero-frequency and
  // (even n) Nyquist bins are real with twice the variance, every other bin enters twice
  double variance = 2.0 * scale[0] * scale[0];
  for (int k = 1; k < bins; ++k) {
    variance += (nyquist(k) ? 2.0 : 4.0) * scale[k] * scale[k];
  }
  const double sigma = std::sqrt(variance) / n;

  std::vector<double> re(bins), im(bins);
  for (int k = 0; k < bins; ++k) {
    re[k] = scale[k] * standardNormal(rng);
    im[k] = scale[k] * standardNormal(rng);
  }
  // real-valued bins: zero frequency, and the Nyquist one for even n
  im[0] = 0.0;
  re[0] *= std::numbers::sqrt2;
  if (nyquist(bins - 1)) {
    im[bins - 1] = 0.0;
    re[bins - 1] *= std::numbers::sqrt2;
  }
  std::vector<double> out(n);
  // inverse real DFT, written out: n is an episode (100 steps), so O(n^2) is nothing
  for (int t = 0; t < n; ++t) {
    double y = re[0];
    for (int k = 1; k < bins; ++k) {
      const double phase = 2.0 * std::numbers::pi * k * t / n;
      const double term = re[k] * std::cos(phase) - im[k] * std::sin(phase);
      y += nyquist(k) ? term : 2.0 * term;
    }
    out[t] = y / n / sigma;
  }
  return out;
}

}  // namespace fes::rl
