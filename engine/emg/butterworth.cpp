// Butterworth design: the N prototype poles on the unit circle's left half, the
// low-pass -> band-pass (s -> (s^2 + W0^2) / (B s)) or low-pass -> high-pass (s -> Wc / s)
// transformation, the bilinear transform z = (2 fs + s) / (2 fs - s) with the edges
// prewarped (W = 2 fs tan(pi f / fs)), and one real second-order section per conjugate pair.
#include "emg/butterworth.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/json_input.h"

namespace fes::emg {
namespace {

using Complex = std::complex<double>;
using json_input::formatNumber;

constexpr int kMaxOrder = 10;

// Prototype poles with Im >= 0 (the others are their conjugates): exp(j pi (2k + N + 1) / 2N).
// The real pole of an odd order is returned as exactly -1.
std::vector<Complex> upperPrototypePoles(int order) {
  std::vector<Complex> poles;
  for (int k = 0; k < order; ++k) {
    const double theta = std::numbers::pi * (2.0 * k + order + 1.0) / (2.0 * order);
    if (2 * k + order + 1 == 2 * order) {
      poles.emplace_back(-1.0, 0.0);
    } else if (theta < std::numbers::pi) {
      poles.push_back(std::polar(1.0, theta));
    }
  }
  return poles;
}

double prewarp(double frequency_hz, double sample_rate_hz) {
  return 2.0 * sample_rate_hz * std::tan(std::numbers::pi * frequency_hz / sample_rate_hz);
}

Complex bilinear(Complex s, double fs2) { return (fs2 + s) / (fs2 - s); }

// Denominator 1 + a1 z^-1 + a2 z^-2 with roots z_a, z_b (a conjugate pair or both real).
void setPoles(Biquad& section, Complex za, Complex zb) {
  section.a1 = -(za + zb).real();
  section.a2 = (za * zb).real();
}

std::string checkCommon(int order, double sample_rate_hz) {
  if (order < 1 || order > kMaxOrder) {
    return "filter order " + std::to_string(order) + " is outside the allowed range [1, " +
           std::to_string(kMaxOrder) + "]";
  }
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    return "sample rate " + formatNumber(sample_rate_hz) + " Hz must be a positive number";
  }
  return {};
}

std::string checkEdge(const char* what, double frequency_hz, double sample_rate_hz) {
  const double nyquist = sample_rate_hz / 2.0;
  if (!(frequency_hz > 0.0 && frequency_hz < nyquist)) {
    return std::string(what) + " " + formatNumber(frequency_hz) +
           " Hz is outside the allowed range (0, " + formatNumber(nyquist) +
           ") Hz (below the Nyquist frequency)";
  }
  return {};
}

}  // namespace

Result<IirFilter> designButterworthBandPass(int order, double low_hz, double high_hz,
                                            double sample_rate_hz) {
  for (const std::string& message :
       {checkCommon(order, sample_rate_hz), checkEdge("low edge", low_hz, sample_rate_hz),
        checkEdge("high edge", high_hz, sample_rate_hz)}) {
    if (!message.empty()) return Error{"Butterworth band-pass: " + message};
  }
  if (!(low_hz < high_hz)) {
    return Error{"Butterworth band-pass: low edge " + formatNumber(low_hz) +
                 " Hz must be below the high edge " + formatNumber(high_hz) + " Hz"};
  }
  const double fs2 = 2.0 * sample_rate_hz;
  const double w_low = prewarp(low_hz, sample_rate_hz);
  const double w_high = prewarp(high_hz, sample_rate_hz);
  const double bandwidth = w_high - w_low;
  const double centre_sq = w_low * w_high;

  IirFilter filter{sample_rate_hz, {}};
  // one analog section B s / ((s - a)(s - b)) -> k (1 - z^-2) / ((1 - za z^-1)(1 - zb z^-1))
  const auto add_section = [&](Complex a, Complex b) {
    Biquad section;
    const double gain = (bandwidth * fs2 / ((fs2 - a) * (fs2 - b))).real();
    section.b0 = gain;
    section.b1 = 0.0;
    section.b2 = -gain;
    setPoles(section, bilinear(a, fs2), bilinear(b, fs2));
    filter.sections.push_back(section);
  };
  for (const Complex p : upperPrototypePoles(order)) {
    // each prototype pole p gives the two roots of s^2 - p B s + W0^2; the larger one from
    // the quadratic formula, the smaller from the product (no cancellation when B >> W0)
    const Complex half = p * bandwidth / 2.0;
    const Complex root = std::sqrt(half * half - centre_sq);
    const Complex big = std::abs(half + root) >= std::abs(half - root) ? half + root : half - root;
    const Complex small = centre_sq / big;
    if (p.imag() == 0.0) {
      add_section(big, small);  // real prototype pole: the two roots form one real section
    } else {
      add_section(big, std::conj(big));
      add_section(small, std::conj(small));
    }
  }
  return filter;
}

Result<IirFilter> designButterworthHighPass(int order, double cutoff_hz, double sample_rate_hz) {
  for (const std::string& message :
       {checkCommon(order, sample_rate_hz), checkEdge("cutoff", cutoff_hz, sample_rate_hz)}) {
    if (!message.empty()) return Error{"Butterworth high-pass: " + message};
  }
  const double fs2 = 2.0 * sample_rate_hz;
  const double w_cut = prewarp(cutoff_hz, sample_rate_hz);
  IirFilter filter{sample_rate_hz, {}};
  for (const Complex p : upperPrototypePoles(order)) {
    const Complex q = w_cut / p;
    Biquad section;
    if (p.imag() == 0.0) {
      // s / (s - q) -> k (1 - z^-1) / (1 - zq z^-1)
      const double gain = (fs2 / (fs2 - q)).real();
      section.b0 = gain;
      section.b1 = -gain;
      section.b2 = 0.0;
      section.a1 = -bilinear(q, fs2).real();
      section.a2 = 0.0;
    } else {
      // s^2 / ((s - q)(s - q*)) -> k (1 - z^-1)^2 / ((1 - zq z^-1)(1 - zq* z^-1))
      const double gain = (fs2 * fs2 / ((fs2 - q) * (fs2 - std::conj(q)))).real();
      section.b0 = gain;
      section.b1 = -2.0 * gain;
      section.b2 = gain;
      setPoles(section, bilinear(q, fs2), bilinear(std::conj(q), fs2));
    }
    filter.sections.push_back(section);
  }
  return filter;
}

std::complex<double> frequencyResponse(const IirFilter& filter, double frequency_hz) {
  const Complex z1 =
      std::polar(1.0, -2.0 * std::numbers::pi * frequency_hz / filter.sample_rate_hz);
  const Complex z2 = z1 * z1;
  Complex response = 1.0;
  for (const Biquad& s : filter.sections) {
    response *= (s.b0 + s.b1 * z1 + s.b2 * z2) / (1.0 + s.a1 * z1 + s.a2 * z2);
  }
  return response;
}

std::vector<double> filterCausal(const IirFilter& filter, std::span<const double> signal) {
  std::vector<double> y(signal.begin(), signal.end());
  for (const Biquad& s : filter.sections) {
    double state1 = 0.0, state2 = 0.0;
    for (double& v : y) {
      const double x = v;
      const double out = s.b0 * x + state1;
      state1 = s.b1 * x - s.a1 * out + state2;
      state2 = s.b2 * x - s.a2 * out;
      v = out;
    }
  }
  return y;
}

std::vector<double> filterZeroPhase(const IirFilter& filter, std::span<const double> signal,
                                    std::size_t pad_samples) {
  const std::size_t n = signal.size();
  if (n == 0) return {};
  const std::size_t pad = std::min(pad_samples, n - 1);
  // odd reflection about the end samples keeps the value and slope continuous
  std::vector<double> extended;
  extended.reserve(n + 2 * pad);
  for (std::size_t i = pad; i >= 1; --i) extended.push_back(2.0 * signal[0] - signal[i]);
  extended.insert(extended.end(), signal.begin(), signal.end());
  for (std::size_t i = 1; i <= pad; ++i)
    extended.push_back(2.0 * signal[n - 1] - signal[n - 1 - i]);

  std::vector<double> forward = filterCausal(filter, extended);
  std::reverse(forward.begin(), forward.end());
  std::vector<double> backward = filterCausal(filter, forward);
  std::reverse(backward.begin(), backward.end());
  return {backward.begin() + static_cast<std::ptrdiff_t>(pad),
          backward.begin() + static_cast<std::ptrdiff_t>(pad + n)};
}

}  // namespace fes::emg
