#pragma once
// Butterworth IIR filters designed by the textbook route (no design library in Debian):
// analog prototype poles -> frequency transformation (band-pass or high-pass) ->
// prewarped bilinear transform -> cascaded second-order sections. Plus causal and
// zero-phase (forward-backward) filtering. Frequencies in Hz, as they are specified.
#include <complex>
#include <cstddef>
#include <span>
#include <vector>

#include "core/result.h"

namespace fes::emg {

// One second-order section, a0 = 1:
// y[n] = b0 x[n] + b1 x[n-1] + b2 x[n-2] - a1 y[n-1] - a2 y[n-2]
struct Biquad {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0;
  double a1 = 0.0, a2 = 0.0;
};

struct IirFilter {
  double sample_rate_hz = 0.0;
  std::vector<Biquad> sections;  // applied in order
};

// Band-pass of prototype order `order` (1-10): 2 * order poles, order sections; -3 dB at
// low_hz and high_hz, which are prewarped so the digital edges are exact.
// Requires 0 < low_hz < high_hz < sample_rate_hz / 2.
Result<IirFilter> designButterworthBandPass(int order, double low_hz, double high_hz,
                                            double sample_rate_hz);
// High-pass of order `order` (1-10), -3 dB at cutoff_hz (prewarped), unit gain at Nyquist.
// Requires 0 < cutoff_hz < sample_rate_hz / 2.
Result<IirFilter> designButterworthHighPass(int order, double cutoff_hz, double sample_rate_hz);

// H(e^{j 2 pi f / fs}) of the whole cascade.
std::complex<double> frequencyResponse(const IirFilter& filter, double frequency_hz);

// Direct form II transposed, zero initial state.
std::vector<double> filterCausal(const IirFilter& filter, std::span<const double> signal);
// Forward then backward: zero phase, magnitude |H|^2. The signal is extended at both ends by
// `pad_samples` (at most size - 1) of its odd reflection, so the start-up transients decay
// outside the returned samples.
std::vector<double> filterZeroPhase(const IirFilter& filter, std::span<const double> signal,
                                    std::size_t pad_samples);

}  // namespace fes::emg
