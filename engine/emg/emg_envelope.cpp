#include "emg/emg_envelope.h"

#include <algorithm>
#include <cmath>

namespace fes::emg {

Result<IirFilter> designEmgFilter(const EnvelopeOptions& options, double sample_rate_hz) {
  if (options.high_hz >= sample_rate_hz / 2.0) {
    return designButterworthHighPass(options.filter_order, options.low_hz, sample_rate_hz);
  }
  return designButterworthBandPass(options.filter_order, options.low_hz, options.high_hz,
                                   sample_rate_hz);
}

std::size_t rmsWindowSamples(const EnvelopeOptions& options, double sample_rate_hz) {
  const double samples = options.rms_window_s * sample_rate_hz;
  // nearest odd integer: 2 * round((samples - 1) / 2) + 1
  const double half = std::max(0.0, std::round((samples - 1.0) / 2.0));
  return 2 * static_cast<std::size_t>(half) + 1;
}

std::vector<double> movingRms(std::span<const double> signal, std::size_t window) {
  const std::size_t n = signal.size();
  // prefix sums of squares: each window's mean in O(1)
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + signal[i] * signal[i];
  const std::size_t half = window / 2;
  std::vector<double> rms(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= half ? i - half : 0;
    const std::size_t hi = std::min(n, i + half + 1);
    const double mean_square = (prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo);
    rms[i] = std::sqrt(std::max(0.0, mean_square));  // rounding may leave -1e-17
  }
  return rms;
}

std::vector<double> emgEnvelope(const IirFilter& filter, const EnvelopeOptions& options,
                                std::span<const double> raw) {
  const auto pad =
      static_cast<std::size_t>(std::lround(options.filter_pad_s * filter.sample_rate_hz));
  const std::vector<double> filtered = filterZeroPhase(filter, raw, pad);
  return movingRms(filtered, rmsWindowSamples(options, filter.sample_rate_hz));
}

}  // namespace fes::emg
