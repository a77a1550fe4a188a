#include "emg/synthetic_emg.h"

#include <cmath>
#include <numbers>
#include <random>

#include "emg/butterworth.h"
#include "rl/rng.h"

namespace fes::emg {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kHumHz = 50.0;
constexpr double kDriftHz = 0.3;

// Gaussian noise band-limited to [low, high] Hz, scaled to unit RMS.
std::vector<double> bandLimitedNoise(std::size_t n, double low_hz, double high_hz, double rate,
                                     std::mt19937_64& rng) {
  std::vector<double> white(n);
  rl::fillStandardNormal(white.data(), static_cast<long>(n), rng);
  const auto filter = designButterworthBandPass(4, low_hz, high_hz, rate);
  if (!filter) return white;  // a spec outside (0, Nyquist): white noise instead
  std::vector<double> band = filterCausal(filter.value(), white);
  double sum_sq = 0.0;
  for (const double v : band) sum_sq += v * v;
  const double rms = std::sqrt(sum_sq / static_cast<double>(n));
  if (rms > 0.0) {
    for (double& v : band) v /= rms;
  }
  return band;
}

}  // namespace

EmgRecording synthesizeEmgRecording(const SyntheticEmgSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  const auto n = static_cast<std::size_t>(std::lround(spec.seconds * spec.sample_rate_hz));
  EmgRecording recording;
  recording.source = "synthetic";
  recording.sample_rate_hz = spec.sample_rate_hz;
  recording.time_s.resize(n);
  recording.crank_angle_deg.resize(n);
  recording.crank_unwrapped_deg.resize(n);
  // the closed-form integral of the cadence (RPM * 6 = deg/s)
  const double omega = kTwoPi / spec.cadence_period_s;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / spec.sample_rate_hz;
    const double turned = 6.0 * (spec.mean_cadence_rpm * t +
                                 spec.cadence_swing_rpm * (1.0 - std::cos(omega * t)) / omega);
    recording.time_s[i] = t;
    recording.crank_unwrapped_deg[i] = spec.start_deg + turned;
    recording.crank_angle_deg[i] = wrapDegrees(spec.start_deg + turned);
  }
  const double first_deg = n > 0 ? recording.crank_unwrapped_deg.front() : 0.0;
  const double last_deg = n > 0 ? recording.crank_unwrapped_deg.back() : 0.0;

  for (const SyntheticChannel& c : spec.channels) {
    // the leg's own phase: a left muscle fires 180 deg later in right-crank angle
    const double phase = c.side == Side::left ? 180.0 : 0.0;
    const double width = wrapDegrees(c.off_deg - c.on_deg);
    // revolution k's window: [on + 360 k + jitter_on, on + width + 360 k + jitter_off)
    const auto first_k = static_cast<long>(std::floor((first_deg - phase - c.on_deg) / 360.0)) - 1;
    const auto last_k = static_cast<long>(std::floor((last_deg - phase - c.on_deg) / 360.0)) + 1;
    std::vector<double> jitter_on, jitter_off, gain;
    for (long k = first_k; k <= last_k; ++k) {
      jitter_on.push_back(spec.edge_jitter_deg * rl::standardNormal(rng));
      jitter_off.push_back(spec.edge_jitter_deg * rl::standardNormal(rng));
      gain.push_back(std::max(0.2, 1.0 + spec.amplitude_spread * rl::standardNormal(rng)));
    }
    const std::vector<double> carrier =
        bandLimitedNoise(n, spec.carrier_low_hz, spec.carrier_high_hz, spec.sample_rate_hz, rng);
    std::vector<double> floor_noise(n);
    rl::fillStandardNormal(floor_noise.data(), static_cast<long>(n), rng);
    const double hum_phase = kTwoPi * rl::uniform01(rng);
    const double drift_phase = kTwoPi * rl::uniform01(rng);

    EmgChannel channel;
    channel.muscle = c.muscle;
    channel.side = c.side;
    channel.samples.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double leg_deg = recording.crank_unwrapped_deg[i] - phase;
      const auto k0 = static_cast<long>(std::floor((leg_deg - c.on_deg) / 360.0));
      double burst = 0.0;
      for (long k = k0 - 1; k <= k0 + 1; ++k) {
        if (k < first_k || k > last_k) continue;
        const auto j = static_cast<std::size_t>(k - first_k);
        const double start = c.on_deg + 360.0 * static_cast<double>(k) + jitter_on[j];
        const double end = c.on_deg + width + 360.0 * static_cast<double>(k) + jitter_off[j];
        if (leg_deg >= start && leg_deg < end) burst = gain[j];
      }
      const double t = recording.time_s[i];
      channel.samples[i] =
          c.amplitude_mV * burst * carrier[i] + spec.noise_floor_mV * floor_noise[i] +
          spec.hum_mV * std::sin(kTwoPi * kHumHz * t + hum_phase) + spec.offset_mV +
          spec.drift_mV * std::sin(kTwoPi * kDriftHz * t + drift_phase);
    }
    recording.channels.push_back(std::move(channel));
  }
  return recording;
}

SyntheticEmgSpec exampleRecordingSpec() {
  SyntheticEmgSpec spec;
  spec.seconds = 20.0;
  spec.start_deg = 37.0;
  spec.seed = 2023;
  spec.channels = {
      {MuscleGroup::quadriceps, Side::right, 300.0, 80.0, 0.6},  // wraps past top dead centre
      {MuscleGroup::hamstrings, Side::right, 110.0, 230.0, 0.4},
      {MuscleGroup::gluteus_maximus, Side::right, 10.0, 120.0, 0.3},
      {MuscleGroup::hamstrings, Side::left, 110.0, 230.0, 0.4},
  };
  return spec;
}

}  // namespace fes::emg
