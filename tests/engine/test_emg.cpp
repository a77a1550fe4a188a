// The EMG-based pattern: Butterworth design against the analytic magnitude, the envelope,
// circular statistics, the strict CSV reader, and recovery of known ON intervals from
// synthetic EMG (wrap-around, left channels, varying cadence, jitter, hum, drift).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "emg/butterworth.h"
#include "emg/circular_stats.h"
#include "emg/emg_envelope.h"
#include "emg/emg_pattern.h"
#include "emg/emg_recording.h"
#include "emg/synthetic_emg.h"

namespace fes::emg {
namespace {

constexpr double kPi = std::numbers::pi;

// ---- independent facts about Butterworth filters

double prewarped(double f, double fs) { return 2.0 * fs * std::tan(kPi * f / fs); }

// |H| of the analog Butterworth band-pass at the prewarped frequency: the low-pass prototype
// 1 / sqrt(1 + nu^2N) at nu = (W^2 - Wl Wh) / (W (Wh - Wl)).
double analyticBandPass(int order, double low, double high, double fs, double f) {
  const double w = prewarped(f, fs), wl = prewarped(low, fs), wh = prewarped(high, fs);
  const double nu = (w * w - wl * wh) / (w * (wh - wl));
  return 1.0 / std::sqrt(1.0 + std::pow(nu * nu, order));
}

double analyticHighPass(int order, double cutoff, double fs, double f) {
  const double nu = prewarped(cutoff, fs) / prewarped(f, fs);
  return 1.0 / std::sqrt(1.0 + std::pow(nu * nu, order));
}

// roots of z^2 + a1 z + a2 (the denominator of one section), by the quadratic formula
std::vector<std::complex<double>> sectionPoles(const Biquad& s) {
  if (s.a2 == 0.0) return {std::complex<double>(-s.a1, 0.0)};
  const std::complex<double> disc = std::sqrt(std::complex<double>(s.a1 * s.a1 - 4.0 * s.a2));
  return {(-s.a1 + disc) / 2.0, (-s.a1 - disc) / 2.0};
}

struct BandPassCase {
  int order;
  double low, high, fs;
};

TEST(Butterworth, BandPassMagnitudeMatchesTheAnalyticResponseAtManyFrequencies) {
  for (const BandPassCase& c : {BandPassCase{5, 10, 200, 500}, BandPassCase{5, 10, 240, 500},
                                BandPassCase{4, 20, 150, 1000}, BandPassCase{2, 1, 5, 100},
                                BandPassCase{1, 30, 60, 500}, BandPassCase{8, 40, 45, 500}}) {
    const auto filter = designButterworthBandPass(c.order, c.low, c.high, c.fs);
    ASSERT_TRUE(filter) << filter.error();
    EXPECT_EQ(filter->sections.size(), static_cast<std::size_t>(c.order));
    double worst = 0.0;
    for (int i = 1; i < 1000; ++i) {
      const double f = c.fs / 2.0 * i / 1000.0;
      const double designed = std::abs(frequencyResponse(filter.value(), f));
      worst =
          std::max(worst, std::abs(designed - analyticBandPass(c.order, c.low, c.high, c.fs, f)));
    }
    EXPECT_LT(worst, 1e-9) << "order " << c.order << " " << c.low << "-" << c.high << " Hz";
  }
}

TEST(Butterworth, BandPassIsMinus3dBAtBothEdgesZeroAtDcAndNyquistAndStable) {
  const auto filter = designButterworthBandPass(5, 10.0, 240.0, 500.0);
  ASSERT_TRUE(filter) << filter.error();
  for (const double edge : {10.0, 240.0}) {
    const double gain = std::abs(frequencyResponse(filter.value(), edge));
    EXPECT_NEAR(20.0 * std::log10(gain), -10.0 * std::log10(2.0), 1e-9) << edge << " Hz";
  }
  EXPECT_LT(std::abs(frequencyResponse(filter.value(), 0.0)), 1e-12);
  EXPECT_LT(std::abs(frequencyResponse(filter.value(), 250.0)), 1e-9);
  // the band's geometric centre in the prewarped domain has unit gain
  const double centre =
      500.0 / kPi * std::atan(std::sqrt(prewarped(10, 500) * prewarped(240, 500)) / 1000.0);
  EXPECT_NEAR(std::abs(frequencyResponse(filter.value(), centre)), 1.0, 1e-12);
  int poles = 0;
  double largest = 0.0;
  for (const Biquad& s : filter->sections) {
    EXPECT_DOUBLE_EQ(s.b0 + s.b1 + s.b2, 0.0) << "a zero at z = 1 (DC)";
    for (const auto& p : sectionPoles(s)) {
      ++poles;
      largest = std::max(largest, std::abs(p));
    }
  }
  EXPECT_EQ(poles, 10);
  EXPECT_LT(largest, 1.0);
}

TEST(Butterworth, HighPassMatchesTheAnalyticResponseWithUnitGainAtNyquist) {
  for (const int order : {1, 2, 3, 5, 6}) {
    const auto filter = designButterworthHighPass(order, 10.0, 500.0);
    ASSERT_TRUE(filter) << filter.error();
    double worst = 0.0;
    for (int i = 1; i <= 1000; ++i) {
      const double f = 250.0 * i / 1000.0;
      worst = std::max(worst, std::abs(std::abs(frequencyResponse(filter.value(), f)) -
                                       analyticHighPass(order, 10.0, 500.0, f)));
    }
    EXPECT_LT(worst, 1e-9) << "order " << order;
    EXPECT_NEAR(std::abs(frequencyResponse(filter.value(), 10.0)), std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(std::abs(frequencyResponse(filter.value(), 250.0)), 1.0, 1e-12);
    EXPECT_LT(std::abs(frequencyResponse(filter.value(), 0.0)), 1e-15);
    for (const Biquad& s : filter->sections) {
      for (const auto& p : sectionPoles(s)) EXPECT_LT(std::abs(p), 1.0);
    }
  }
}

TEST(Butterworth, BandPassTendsToTheHighPassAsItsUpperEdgeReachesNyquist) {
  // why the paper's 10-250 Hz at 500 Hz is designed as the 10 Hz high-pass (README.md)
  const auto high_pass = designButterworthHighPass(5, 10.0, 500.0);
  ASSERT_TRUE(high_pass);
  double previous = INFINITY;
  for (const double upper : {240.0, 249.0, 249.9, 249.99}) {
    const auto band_pass = designButterworthBandPass(5, 10.0, upper, 500.0);
    ASSERT_TRUE(band_pass) << band_pass.error();
    double worst = 0.0;
    for (int f = 1; f <= 200; ++f) {
      worst = std::max(worst, std::abs(std::abs(frequencyResponse(band_pass.value(), f)) -
                                       std::abs(frequencyResponse(high_pass.value(), f))));
    }
    EXPECT_LT(worst, previous) << upper;
    previous = worst;
  }
  EXPECT_LT(previous, 1e-5);
  const auto emg = designEmgFilter(EnvelopeOptions{}, 500.0);
  ASSERT_TRUE(emg);
  EXPECT_EQ(emg->sections.size(), 3u) << "5th-order high-pass: 2 biquads + 1 first-order";
}

TEST(Butterworth, RejectsEdgesOutsideZeroToNyquist) {
  const auto at_nyquist = designButterworthBandPass(5, 10.0, 250.0, 500.0);
  ASSERT_FALSE(at_nyquist);
  EXPECT_NE(at_nyquist.error().find("(0, 250) Hz"), std::string::npos) << at_nyquist.error();
  EXPECT_FALSE(designButterworthBandPass(5, 100.0, 50.0, 500.0));
  EXPECT_FALSE(designButterworthBandPass(0, 10.0, 50.0, 500.0));
  EXPECT_FALSE(designButterworthHighPass(11, 10.0, 500.0));
  EXPECT_FALSE(designButterworthHighPass(5, -1.0, 500.0));
}

std::vector<double> sine(double f, double fs, std::size_t n, double phase = 0.0) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] = std::sin(2.0 * kPi * f * static_cast<double>(i) / fs + phase);
  return x;
}

TEST(Butterworth, CausalFilteringOfASineHasTheDesignedGainAndPhase) {
  const auto filter = designButterworthBandPass(5, 10.0, 200.0, 500.0);
  ASSERT_TRUE(filter);
  for (const double f : {12.0, 50.0, 180.0}) {
    const std::complex<double> h = frequencyResponse(filter.value(), f);
    const std::vector<double> y = filterCausal(filter.value(), sine(f, 500.0, 5000));
    const std::vector<double> expected = sine(f, 500.0, 5000, std::arg(h));
    double worst = 0.0;
    for (std::size_t i = 2500; i < 5000; ++i) {  // after the transient
      worst = std::max(worst, std::abs(y[i] - std::abs(h) * expected[i]));
    }
    EXPECT_LT(worst, 1e-6) << f << " Hz";
  }
}

TEST(Butterworth, ZeroPhaseFilteringKeepsTheBandWithoutDelayAndRemovesDrift) {
  const auto filter = designEmgFilter(EnvelopeOptions{}, 500.0);
  ASSERT_TRUE(filter);
  const std::size_t n = 5000;
  std::vector<double> x = sine(80.0, 500.0, n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] += 2.0 + std::sin(2.0 * kPi * 0.3 * static_cast<double>(i) / 500.0);
  const std::vector<double> y = filterZeroPhase(filter.value(), x, 250);
  const double gain = std::norm(frequencyResponse(filter.value(), 80.0));  // |H|^2
  const std::vector<double> band = sine(80.0, 500.0, n);
  double worst = 0.0;
  for (std::size_t i = 250; i < n - 250; ++i)
    worst = std::max(worst, std::abs(y[i] - gain * band[i]));
  EXPECT_LT(worst, 2e-3) << "the 80 Hz sine comes through in phase; offset and 0.3 Hz drift go";
}

// ---- envelope and circular statistics

TEST(EmgEnvelope, MovingRmsOfASineIsItsAmplitudeOverRootTwo) {
  EXPECT_EQ(rmsWindowSamples(EnvelopeOptions{}, 500.0), 13u);
  EnvelopeOptions fifty;
  fifty.rms_window_s = 0.050;
  EXPECT_EQ(rmsWindowSamples(fifty, 500.0), 25u);
  const std::vector<double> x = sine(100.0, 500.0, 1000);  // 5 samples per period
  const std::vector<double> rms = movingRms(x, 25);        // 5 whole periods
  for (std::size_t i = 12; i < 1000 - 12; ++i) EXPECT_NEAR(rms[i], std::sqrt(0.5), 1e-12);
  const std::vector<double> constant(10, -3.0);
  for (const double v : movingRms(constant, 5)) EXPECT_DOUBLE_EQ(v, 3.0);
}

TEST(CircularStats, MeanAcrossTopDeadCentreAndSpread) {
  const std::vector<double> angles{350.0, 10.0};
  const CircularSummary s = circularSummary(angles);
  EXPECT_NEAR(std::remainder(s.mean_deg, 360.0), 0.0, 1e-12);
  EXPECT_NEAR(s.resultant, std::cos(10.0 * kPi / 180.0), 1e-12);
  EXPECT_NEAR(s.sd_deg, std::sqrt(-2.0 * std::log(std::cos(10.0 * kPi / 180.0))) * 180.0 / kPi,
              1e-9);
  const std::vector<double> same{123.0, 123.0 + 720.0};
  EXPECT_NEAR(circularSummary(same).mean_deg, 123.0, 1e-9);
  EXPECT_NEAR(circularSummary(same).sd_deg, 0.0, 1e-6);
}

// ---- the CSV reader

std::string smallCsv() {
  SyntheticEmgSpec spec;
  spec.seconds = 4.0;
  spec.channels = {{MuscleGroup::quadriceps, Side::right, 300.0, 60.0, 0.5},
                   {MuscleGroup::hamstrings, Side::left, 100.0, 200.0, 0.5}};
  return formatEmgCsv(synthesizeEmgRecording(spec));
}

// the CSV with line `line` (1 = header) replaced
std::string withLine(const std::string& csv, std::size_t line, const std::string& text) {
  std::istringstream in(csv);
  std::string out, current;
  for (std::size_t l = 1; std::getline(in, current); ++l)
    out += (l == line ? text : current) + "\n";
  return out;
}

std::string parseError(const std::string& csv) {
  const auto r = parseEmgRecording(csv, "ride.csv");
  return r ? std::string("(accepted)") : r.error();
}

void expectAll(const std::string& message, std::initializer_list<const char*> parts) {
  for (const char* part : parts) {
    EXPECT_NE(message.find(part), std::string::npos)
        << "\"" << part << "\" missing in: " << message;
  }
}

TEST(EmgRecording, ReadsItsOwnCsvBack) {
  const auto r = parseEmgRecording(smallCsv(), "ride.csv");
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->time_s.size(), 2000u);
  ASSERT_EQ(r->channels.size(), 2u);
  EXPECT_EQ(r->channels[1].name(), "hamstrings_left");
  EXPECT_NEAR(r->sample_rate_hz, 500.0, 1e-6);
  // 60 RPM + 10 sin(2 pi t / 8 s), integrated to the last sample at 3.998 s
  const double t = 3.998, omega = 2.0 * kPi / 8.0;
  const double turned_deg = 6.0 * (60.0 * t + 10.0 * (1.0 - std::cos(omega * t)) / omega);
  EXPECT_NEAR(r->completeRevolutions(), turned_deg / 360.0, 2e-5) << "angles printed to 0.01 deg";
  EXPECT_EQ(r->crank_unwrapped_deg.size(), 2000u);
  EXPECT_GT(r->crank_unwrapped_deg.back(), 360.0 * 4);
}

TEST(EmgRecording, AcceptsWindowsLineEndsAndSpacesAroundFields) {
  std::string crlf;
  std::istringstream in(smallCsv());
  for (std::string line; std::getline(in, line);) {
    for (std::size_t comma = line.find(','); comma != std::string::npos;
         comma = line.find(',', comma + 3)) {
      line.replace(comma, 1, " , ");
    }
    crlf += line + "\r\n";
  }
  const auto r = parseEmgRecording(crlf, "ride.csv");
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->time_s.size(), 2000u);
}

// The synthetic generator follows the project's convention as fes::Pattern evaluates it: a
// left channel of window [110, 230) fires exactly where leftIntensity is 1.
TEST(SyntheticEmg, LeftBurstsFollowPatternLeftIntensity) {
  SyntheticEmgSpec spec;
  spec.seed = 9;
  spec.noise_floor_mV = spec.hum_mV = spec.offset_mV = spec.drift_mV = 0.0;
  spec.edge_jitter_deg = 0.0;
  spec.channels = {{MuscleGroup::hamstrings, Side::left, 110.0, 230.0, 0.4}};
  const EmgRecording recording = synthesizeEmgRecording(spec);
  Pattern pattern;
  pattern.name = "truth";
  pattern.muscles = {{MuscleGroup::hamstrings, 110.0, 230.0, 1.0}};
  std::size_t disagree = 0;
  for (std::size_t i = 0; i < recording.time_s.size(); ++i) {
    const double theta = recording.crank_angle_deg[i] * kPi / 180.0;
    const bool stimulated = pattern.leftIntensity(MuscleGroup::hamstrings, theta) > 0.0;
    const bool active = recording.channels[0].samples[i] != 0.0;
    if (stimulated != active) ++disagree;
  }
  EXPECT_EQ(disagree, 0u);
}

TEST(EmgRecording, HeaderErrorsNameLineColumnAndTheAllowedNames) {
  const std::string csv = smallCsv();
  expectAll(parseError(withLine(csv, 1, "time_s,crank_deg,quadriceps_right,hamstrings_left")),
            {"ride.csv", "line 1, column 2", "crank_angle_deg", "\"crank_deg\""});
  expectAll(parseError(withLine(csv, 1, "time_s,crank_angle_deg,quadricep_right,hamstrings_left")),
            {"line 1, column 3", "\"quadricep_right\"", "did you mean \"quadriceps_right\"",
             "gluteus_maximus"});
  expectAll(parseError(withLine(csv, 1, "time_s,crank_angle_deg,hamstrings_left,hamstrings_left")),
            {"line 1, column 4", "repeats column 3"});
  expectAll(parseError("time_s,crank_angle_deg\n0,0\n"), {"no EMG channel"});
  expectAll(parseError(""), {"ride.csv", "empty"});
}

TEST(EmgRecording, RowErrorsNameLineColumnValueAndRange) {
  const std::string csv = smallCsv();
  expectAll(parseError(withLine(csv, 7, "0.0100,3.00,nan,0.1")),
            {"ride.csv: line 7, column 3 (quadriceps_right)", "\"nan\"", "not a finite number"});
  expectAll(parseError(withLine(csv, 7, "0.0100,3.00,abc,0.1")),
            {"line 7, column 3", "not a number"});
  expectAll(parseError(withLine(csv, 7, "0.0100,360,0.1,0.1")),
            {"line 7, column 2 (crank_angle_deg)", "360", "[0, 360) deg"});
  expectAll(parseError(withLine(csv, 7, "0.0100,3.00,0.1")),
            {"line 7 has 3 fields", "header has 4"});
  expectAll(parseError(withLine(csv, 7, "0.0080,3.00,0.1,0.1")),
            {"line 7, column 1 (time_s)", "time_s must increase"});
  expectAll(parseError(withLine(csv, 7, "")), {"line 7 is empty"});
}

TEST(EmgRecording, RejectsAnotherSamplingRateAndSaysTheMeasuredOne) {
  SyntheticEmgSpec spec;
  spec.seconds = 8.0;
  spec.sample_rate_hz = 250.0;
  spec.channels = {{MuscleGroup::quadriceps, Side::right, 300.0, 60.0, 0.5}};
  expectAll(parseError(formatEmgCsv(synthesizeEmgRecording(spec))),
            {"ride.csv", "column 1 (time_s)", "measured sampling rate is 250.00 Hz", "500 Hz",
             "497.5 to 502.5 Hz"});
  // one dropped sample: the rate is still about 500 Hz, the step is not
  std::string csv = smallCsv();
  csv = withLine(csv, 101, "");
  std::string gapped;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) gapped += line + "\n";
  }
  expectAll(parseError(gapped), {"line 101, column 1 (time_s)", "step of 4.000 ms", "2 ms steps"});
}

TEST(EmgRecording, RejectsBackwardPedallingAndTooFewRevolutions) {
  const std::string csv = smallCsv();
  const auto r = parseEmgRecording(csv, "ride.csv");
  ASSERT_TRUE(r);
  char row[128];
  std::snprintf(row, sizeof row, "%.4f,%.2f,0.1,0.1", r->time_s[20],
                wrapDegrees(r->crank_angle_deg[19] - 10.0));
  expectAll(parseError(withLine(csv, 22, row)),
            {"line 22, column 2 (crank_angle_deg)", "backwards", "pedal forward"});
  SyntheticEmgSpec spec;
  spec.seconds = 2.5;
  spec.cadence_swing_rpm = 0.0;
  spec.channels = {{MuscleGroup::quadriceps, Side::right, 300.0, 60.0, 0.5}};
  expectAll(parseError(formatEmgCsv(synthesizeEmgRecording(spec))),
            {"ride.csv", "column 2 (crank_angle_deg)", "2.50 revolutions", "lines 2-1251",
             "at least 3 complete revolutions"});
}

// ---- recovery of known intervals

double circularError(double a_deg, double b_deg) {
  return std::abs(std::remainder(a_deg - b_deg, 360.0));
}

// The largest ON or OFF error of the pattern against the spec's true windows (each muscle
// group once in the truth), and that every true window is found.
double worstWindowError(const Pattern& pattern, const SyntheticEmgSpec& spec) {
  double worst = 0.0;
  for (const SyntheticChannel& c : spec.channels) {
    const StimulationWindow* w = pattern.window(c.muscle);
    EXPECT_NE(w, nullptr) << toString(c.muscle);
    if (w == nullptr) return INFINITY;
    worst =
        std::max({worst, circularError(w->on_deg, c.on_deg), circularError(w->off_deg, c.off_deg)});
  }
  return worst;
}

constexpr double kToleranceDeg = 5.0;

TEST(EmgPattern, RecoversKnownIntervalsIncludingOneWrappingPastZero) {
  double worst = 0.0, worst_sd = 0.0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SyntheticEmgSpec spec;
    spec.seed = seed;
    spec.start_deg = 47.0 * static_cast<double>(seed);
    spec.channels = {{MuscleGroup::quadriceps, Side::right, 300.0, 80.0, 0.6},
                     {MuscleGroup::hamstrings, Side::right, 110.0, 230.0, 0.4},
                     {MuscleGroup::gluteus_maximus, Side::right, 10.0, 120.0, 0.3}};
    const auto r = emgPattern(synthesizeEmgRecording(spec));
    ASSERT_TRUE(r) << r.error();
    ASSERT_EQ(r->pattern.muscles.size(), 3u);
    const double error = worstWindowError(r->pattern, spec);
    EXPECT_LT(error, kToleranceDeg) << "seed " << seed;
    worst = std::max(worst, error);
    for (std::size_t i = 0; i < spec.channels.size(); ++i) {
      const ChannelActivity& c = r->channels[i];
      EXPECT_TRUE(c.used) << c.channel << ": " << c.reason;
      // 20 s at 60 RPM: 19 revolutions lie wholly inside the recording at any cut angle
      EXPECT_GE(c.on_deg.size(), 17u) << c.channel;
      // the reported spread is an honest uncertainty: the error of the mean is within 4
      // standard errors (sd / sqrt(revolutions))
      const double root_n = std::sqrt(static_cast<double>(c.on_deg.size()));
      EXPECT_LT(circularError(c.on.mean_deg, spec.channels[i].on_deg), 4.0 * c.on.sd_deg / root_n);
      EXPECT_LT(circularError(c.off.mean_deg, spec.channels[i].off_deg),
                4.0 * c.off.sd_deg / root_n);
      EXPECT_LT(c.on.sd_deg, 15.0) << c.channel;
      worst_sd = std::max({worst_sd, c.on.sd_deg, c.off.sd_deg});
    }
  }
  std::printf("worst ON/OFF error over 6 seeds x 3 muscles: %.2f deg; largest sd %.2f deg\n", worst,
              worst_sd);
}

TEST(EmgPattern, LeftChannelsAreRotatedToTheRightLegAndPooled) {
  SyntheticEmgSpec spec;
  spec.seed = 11;
  spec.channels = {{MuscleGroup::hamstrings, Side::left, 110.0, 230.0, 0.4},
                   {MuscleGroup::quadriceps, Side::left, 320.0, 70.0, 0.5},
                   {MuscleGroup::quadriceps, Side::right, 320.0, 70.0, 0.5}};
  const auto r = emgPattern(synthesizeEmgRecording(spec));
  ASSERT_TRUE(r) << r.error();
  EXPECT_LT(worstWindowError(r->pattern, spec), kToleranceDeg);
  ASSERT_EQ(r->groups.size(), 2u);
  const GroupActivity& quadriceps = r->groups[0];
  EXPECT_EQ(quadriceps.muscle, MuscleGroup::quadriceps);
  EXPECT_EQ(quadriceps.channels.size(), 2u);
  EXPECT_EQ(quadriceps.revolutions,
            static_cast<int>(r->channels[1].on_deg.size() + r->channels[2].on_deg.size()));
  // a left channel alone reports the right-leg window, not its own crank angles
  EXPECT_LT(circularError(r->channels[0].on.mean_deg, 110.0), kToleranceDeg);
}

TEST(EmgPattern, RecoversIntervalsAtSlowAndFastVaryingCadence) {
  for (const double rpm : {35.0, 90.0}) {
    SyntheticEmgSpec spec;
    spec.seed = 5;
    spec.seconds = rpm < 50.0 ? 30.0 : 15.0;
    spec.mean_cadence_rpm = rpm;
    spec.cadence_swing_rpm = rpm / 5.0;
    spec.channels = {{MuscleGroup::quadriceps, Side::right, 330.0, 90.0, 0.6},
                     {MuscleGroup::hamstrings, Side::right, 100.0, 210.0, 0.4}};
    const auto r = emgPattern(synthesizeEmgRecording(spec));
    ASSERT_TRUE(r) << r.error();
    const double error = worstWindowError(r->pattern, spec);
    EXPECT_LT(error, kToleranceDeg) << rpm << " RPM";
    std::printf("%.0f RPM: worst error %.2f deg over %zu + %zu revolutions\n", rpm, error,
                r->channels[0].on_deg.size(), r->channels[1].on_deg.size());
  }
}

TEST(EmgPattern, ASilentChannelIsLeftOutAndAllSilentIsAnError) {
  SyntheticEmgSpec spec;
  spec.seed = 3;
  spec.channels = {{MuscleGroup::quadriceps, Side::right, 300.0, 80.0, 0.6},
                   {MuscleGroup::gluteus_maximus, Side::right, 10.0, 120.0, 0.0}};
  const auto r = emgPattern(synthesizeEmgRecording(spec));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->pattern.muscles.size(), 1u);
  EXPECT_EQ(r->pattern.window(MuscleGroup::gluteus_maximus), nullptr);
  EXPECT_FALSE(r->channels[1].used);
  EXPECT_NE(r->channels[1].reason.find("no crank-locked burst"), std::string::npos)
      << r->channels[1].reason;
  spec.channels = {spec.channels[1]};
  const auto silent = emgPattern(synthesizeEmgRecording(spec));
  ASSERT_FALSE(silent);
  expectAll(silent.error(), {"synthetic", "gluteus_maximus_right", "no crank-locked burst"});
}

TEST(EmgPattern, DescriptionNamesTheRecordingAndTheRevolutionsUsed) {
  SyntheticEmgSpec spec;
  spec.seed = 4;
  spec.channels = {{MuscleGroup::hamstrings, Side::right, 110.0, 230.0, 0.4}};
  EmgRecording recording = synthesizeEmgRecording(spec);
  recording.source = "/data/rider7/ride.csv";
  const auto r = emgPattern(recording);
  ASSERT_TRUE(r) << r.error();
  const std::string& d = r->pattern.description;
  const std::string revolutions = std::to_string(r->groups[0].revolutions) + " revolutions";
  expectAll(d, {"'ride.csv'", "hamstrings from hamstrings_right", revolutions.c_str(),
                "Butterworth", "26 ms RMS"});
  EXPECT_EQ(r->pattern.name, "emg-based");
  EXPECT_TRUE(validatePattern(r->pattern, "x").empty());
  EXPECT_TRUE(parsePattern(toJson(r->pattern), "x")) << "writes a valid fescycle.pattern/1";
}

// ---- the shipped example recording

TEST(EmgExample, ShippedRecordingIsItsGeneratorsOutputAndGivesItsTrueWindows) {
  const std::string path = std::string(FES_RESOURCES_DIR) + "/emg/example_recording.csv";
  const SyntheticEmgSpec spec = exampleRecordingSpec();
  const EmgRecording generated = synthesizeEmgRecording(spec);
  if (std::getenv("FES_WRITE_EMG_EXAMPLE") != nullptr) {  // how the file was made
    ASSERT_EQ(writeTextFileAtomically(path, formatEmgCsv(generated)), "");
  }
  const auto shipped = loadEmgRecording(path);
  ASSERT_TRUE(shipped) << shipped.error();
  ASSERT_EQ(shipped->time_s.size(), generated.time_s.size());
  ASSERT_EQ(shipped->channels.size(), generated.channels.size());
  double worst_emg = 0.0, worst_angle = 0.0;
  for (std::size_t i = 0; i < generated.time_s.size(); ++i) {
    worst_angle = std::max(
        worst_angle, circularError(shipped->crank_angle_deg[i], generated.crank_angle_deg[i]));
    for (std::size_t c = 0; c < generated.channels.size(); ++c) {
      worst_emg = std::max(
          worst_emg, std::abs(shipped->channels[c].samples[i] - generated.channels[c].samples[i]));
    }
  }
  EXPECT_LE(worst_angle, 0.005 + 1e-9) << "printed to 0.01 deg";
  EXPECT_LE(worst_emg, 0.000005 + 1e-9) << "printed to 0.00001 mV";
  const auto r = emgPattern(shipped.value());
  ASSERT_TRUE(r) << r.error();
  const double error = worstWindowError(r->pattern, spec);
  EXPECT_LT(error, kToleranceDeg);
  std::printf("example: worst ON/OFF error %.2f deg\n", error);
  std::ifstream size_probe(path, std::ios::ate | std::ios::binary);
  EXPECT_LT(static_cast<long>(size_probe.tellg()), 2'000'000L);
}

}  // namespace
}  // namespace fes::emg
