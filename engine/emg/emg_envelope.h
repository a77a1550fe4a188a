#pragma once
// From raw surface EMG to its activation envelope: the paper's 5th-order Butterworth
// 10-250 Hz band-pass (applied forward-backward, zero phase), then a centred moving RMS.
// Why the 250 Hz edge becomes a high-pass at 500 Hz: README.md beside this file.
#include <cstddef>
#include <span>
#include <vector>

#include "core/result.h"
#include "emg/butterworth.h"

namespace fes::emg {

struct EnvelopeOptions {
  int filter_order = 5;         // Butterworth prototype order
  double low_hz = 10.0;         // removes motion artefacts, electrode offset and drift
  double high_hz = 250.0;       // >= Nyquist: no upper edge (see README.md)
  double rms_window_s = 0.026;  // 13 samples at 500 Hz, 9.4 deg at 60 RPM (README.md: why)
  double filter_pad_s = 0.5;    // odd-reflection padding: 10 time constants of the 10 Hz pole
};

// The band-pass of `options` at `sample_rate_hz`; when high_hz is at or above the Nyquist
// frequency the band has no upper edge and the design is the high-pass at low_hz, the
// exact limit of the prewarped band-pass as its upper edge approaches Nyquist.
Result<IirFilter> designEmgFilter(const EnvelopeOptions& options, double sample_rate_hz);

// Number of samples of the RMS window: rms_window_s * rate, rounded to the nearest odd
// number (so the window is centred on its sample), at least 1.
std::size_t rmsWindowSamples(const EnvelopeOptions& options, double sample_rate_hz);

// sqrt of the mean of x^2 over `window` samples centred on each sample (a window that
// reaches past an end averages the samples it covers).
std::vector<double> movingRms(std::span<const double> signal, std::size_t window);

// Filter (zero phase) then moving RMS: the envelope of one channel.
std::vector<double> emgEnvelope(const IirFilter& filter, const EnvelopeOptions& options,
                                std::span<const double> raw);

}  // namespace fes::emg
