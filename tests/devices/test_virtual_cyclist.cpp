// The virtual cyclist through its ports: the `model` rider reproduces the measured model,
// fatigue follows the Riener-Veltink closed form, profiles differ as RIDERS.md says,
// seeded riders are deterministic and inside their documented ranges, the sensor shows
// its quantisation, latency and noise, and the injected failures happen.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <thread>
#include <vector>

#include "../support/shipped_resources.h"
#include "safety/safety_layer.h"
#include "sim/simulate.h"
#include "virtual_cyclist/virtual_cyclist.h"

namespace {

using fes::devices::RiderTruth;
using fes::devices::VirtualCyclist;
namespace session = fes::session;

constexpr double kUpdate_s = 0.025;  // the stimulator update period of a session

fes::Setup defaultSetup() { return fes::testing::shippedDefaultSetup(); }

fes::Pattern defaultPattern() { return fes::testing::shippedDefaultPattern(); }

std::unique_ptr<VirtualCyclist> cyclistFor(const RiderTruth& truth) {
  auto c = VirtualCyclist::create(defaultSetup(), truth);
  EXPECT_TRUE(c) << c.error();
  return std::move(c).value();
}

struct Ride {
  std::vector<double> time_s;    // after each update
  std::vector<double> true_rpm;  // the rider's true cadence then
  double meanRpm(double from_s, double to_s) const {
    double sum = 0.0;
    int n = 0;
    for (size_t k = 0; k < time_s.size(); ++k) {
      if (time_s[k] > from_s + 1e-9 && time_s[k] <= to_s + 1e-9) {
        sum += true_rpm[k];
        ++n;
      }
    }
    return n > 0 ? sum / n : 0.0;
  }
  // simulatePattern's summary: the mean over the last half of the updates
  double lastHalfMeanRpm() const {
    const size_t half = time_s.size() / 2;
    double sum = 0.0;
    for (size_t k = half; k < time_s.size(); ++k) sum += true_rpm[k];
    return sum / static_cast<double>(time_s.size() - half);
  }
};

// A pattern controller that sees only the ports: every 25 ms read the sensor, send the
// pattern's intensities at the measured angle, wait for the next update.
Ride ridePattern(VirtualCyclist& rider, fes::devices::StimulatorDevice& stimulator,
                 const fes::Pattern& pattern, double seconds,
                 const session::StimulationSettings& settings = {}) {
  Ride ride;
  const long updates = std::lround(seconds / kUpdate_s);
  for (long k = 0; k < updates; ++k) {
    std::array<double, fes::kMuscleGroupCount> right{}, left{};
    if (const auto reading = rider.latest()) {
      const double theta = reading->crank_angle_deg * std::numbers::pi / 180.0;
      for (int g = 0; g < fes::kMuscleGroupCount; ++g) {
        right[g] = pattern.rightIntensity(static_cast<fes::MuscleGroup>(g), theta);
        left[g] = pattern.leftIntensity(static_cast<fes::MuscleGroup>(g), theta);
      }
    }
    stimulator.apply(session::commandFor(settings, right, left));
    rider.waitUntil(static_cast<double>(k + 1) * kUpdate_s);
    ride.time_s.push_back(rider.now_s());
    ride.true_rpm.push_back(rider.trueCadenceRpm());
  }
  return ride;
}

// The `model` rider riding the default pattern through the ports matches simulatePattern
// on the measured model.
TEST(VirtualCyclist, ModelRiderMatchesTheMeasuredModel) {
  const auto pattern = defaultPattern();
  auto measured = fes::CyclingModel::build(defaultSetup());
  ASSERT_TRUE(measured) << measured.error();
  for (const double start_deg : {0.0, 135.0}) {
    fes::SimulationOptions options;
    options.seconds = 10.0;
    options.start_crank_deg = start_deg;
    const auto expected = fes::simulatePattern(measured.value(), pattern, options);
    auto rider = cyclistFor(fes::devices::modelRider());
    rider->startSession(start_deg);
    const auto t0 = std::chrono::steady_clock::now();
    const Ride ride = ridePattern(*rider, rider->device(), pattern, options.seconds);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("start %5.1f deg: simulatePattern %.3f RPM, model rider %.3f RPM (%.3f s wall)\n",
                start_deg, expected.mean_rpm, ride.lastHalfMeanRpm(), wall_s);
    ASSERT_GT(expected.mean_rpm, 20.0);
    EXPECT_NEAR(ride.lastHalfMeanRpm(), expected.mean_rpm, 0.5);
    EXPECT_NEAR(rider->now_s(), expected.seconds, 1e-9);
  }
}

RiderTruth withoutDelay(RiderTruth t) {
  t.transport_delay_s = 0.0;
  return t;
}

// The Riener-Veltink closed form for a drive `a` held from fitness mu0 (written out here
// independently of the implementation).
double closedFormFitness(const fes::devices::FatigueParameters& f, double mu0, double a,
                         double t_s) {
  const double rate = a / f.fatigue_time_s + (1.0 - a) / f.recovery_time_s;
  const double mu_inf =
      (f.minimum_fitness * a / f.fatigue_time_s + (1.0 - a) / f.recovery_time_s) / rate;
  return mu_inf + (mu0 - mu_inf) * std::exp(-t_s * rate);
}

// The S-shaped recruitment of RIDERS.md, written out independently.
double smoothstepRecruitment(double threshold_uC, double saturation_uC, double charge_uC) {
  if (charge_uC <= threshold_uC) return 0.0;
  if (charge_uC >= saturation_uC) return 1.0;
  const double x = (charge_uC - threshold_uC) / (saturation_uC - threshold_uC);
  return 3.0 * x * x - 2.0 * x * x * x;
}

TEST(VirtualCyclist, RecruitmentIsSShapedAndNearSaturationAtTheRigMaximum) {
  const RiderTruth typical = fes::devices::typicalRider();
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    const auto& curve = typical.recruitment[c];
    for (double q = 0.0; q <= 45.0; q += 0.5) {
      EXPECT_NEAR(fes::devices::recruitedFraction(curve, q),
                  smoothstepRecruitment(curve.threshold_uC, curve.saturation_uC, q), 1e-15);
    }
    // the rig's default maximum, 100 mA x 300 us = 30 uC: near, not at, saturation
    const double at_max = fes::devices::recruitedFraction(curve, 30.0);
    std::printf("channel %d: recruited %.3f at 30 uC\n", c, at_max);
    EXPECT_GT(at_max, 0.85);
    EXPECT_LT(at_max, 0.99);
  }
  for (const double bad : {std::nan(""), -5.0, -std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(fes::devices::recruitedFraction(typical.recruitment[0], bad), 0.0);
  }
  // the model rider: linear up to the channel's configured maximum
  const RiderTruth model = fes::devices::modelRider();
  for (const double i : {0.0, 0.1, 0.37, 0.5, 1.0}) {
    EXPECT_NEAR(fes::devices::recruitedFraction(model.recruitment[2], i * 30.0), i, 1e-15);
  }
}

// Constant stimulation of one channel: its fitness follows the closed form to 1e-9; the
// others stay fresh; switching off recovers by the same law, rest too, and fatigue
// carries over into the next session.
TEST(VirtualCyclist, FatigueFollowsTheRienerVeltinkClosedForm) {
  const RiderTruth truth = withoutDelay(fes::devices::typicalRider());
  auto rider = cyclistFor(truth);
  const int channel = session::channelOf(0, fes::MuscleGroup::quadriceps);
  session::StimulationCommand command;
  command.channels[channel] = {60.0, 300.0};  // 18 uC
  const double a = smoothstepRecruitment(truth.recruitment[channel].threshold_uC,
                                         truth.recruitment[channel].saturation_uC, 18.0);
  ASSERT_TRUE(rider->device().apply(command));
  double worst = 0.0;
  for (const double t : {0.5, 1.0, 5.0, 12.5, 20.0}) {
    rider->waitUntil(t);
    const double expected = closedFormFitness(truth.fatigue, 1.0, a, rider->now_s());
    worst = std::max(worst, std::abs(rider->fitness(channel) - expected));
    EXPECT_NEAR(rider->fitness(channel), expected, 1e-9) << "t = " << rider->now_s();
    for (int other = 0; other < session::kStimulationChannels; ++other) {
      if (other != channel) {
        EXPECT_EQ(rider->fitness(other), 1.0);
      }
    }
  }
  const double mu_off = rider->fitness(channel);
  const double t_off = rider->now_s();
  std::printf("a = %.4f: mu(%.3f s) = %.6f, worst deviation from the closed form %.2e\n", a, t_off,
              mu_off, worst);
  EXPECT_LT(mu_off, 0.9);
  // stimulation off: recovery (a = 0) during the session
  ASSERT_TRUE(rider->device().apply(session::StimulationCommand{}));
  rider->waitUntil(30.0);
  const double recovered = closedFormFitness(truth.fatigue, mu_off, 0.0, rider->now_s() - t_off);
  EXPECT_NEAR(rider->fitness(channel), recovered, 1e-9);
  // rest between sessions, then a new session: fatigue carries over
  const double before_rest = rider->fitness(channel);
  rider->rest(60.0);
  EXPECT_NEAR(rider->fitness(channel),
              1.0 - (1.0 - before_rest) * std::exp(-60.0 / truth.fatigue.recovery_time_s), 1e-12);
  const double after_rest = rider->fitness(channel);
  rider->startSession(0.0);
  EXPECT_EQ(rider->fitness(channel), after_rest);
  EXPECT_LT(after_rest, 1.0);
  EXPECT_GT(after_rest, before_rest);
}

TEST(VirtualCyclist, ProfilesDifferInTheDocumentedDirection) {
  const auto pattern = defaultPattern();
  std::map<std::string, Ride> rides;
  for (const RiderTruth& truth : {fes::devices::typicalRider(), fes::devices::weakRider(),
                                  fes::devices::spasticRider(), fes::devices::fatigableRider()}) {
    auto rider = cyclistFor(truth);
    rider->startSession(0.0);
    const auto t0 = std::chrono::steady_clock::now();
    rides[truth.name] = ridePattern(*rider, rider->device(), pattern, 30.0);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Ride& r = rides[truth.name];
    std::printf("%-9s: mean RPM 5-10 s %.2f, 25-30 s %.2f (%.3f s wall for 30 s)\n",
                truth.name.c_str(), r.meanRpm(5.0, 10.0), r.meanRpm(25.0, 30.0), wall_s);
  }
  const double typical = rides["typical"].meanRpm(5.0, 10.0);
  EXPECT_GT(typical, 25.0);
  EXPECT_LT(rides["weak"].meanRpm(5.0, 10.0), typical - 3.0);
  EXPECT_LT(rides["spastic"].meanRpm(5.0, 10.0), typical - 1.0);
  const auto loss = [&](const std::string& name) {
    return rides[name].meanRpm(5.0, 10.0) - rides[name].meanRpm(25.0, 30.0);
  };
  EXPECT_GT(loss("typical"), 0.0);  // every fatiguing rider slows down
  EXPECT_GT(loss("fatigable"), loss("typical") + 2.0);
}

// The ranges of RIDERS.md, restated here as the specification the draws must meet.
void expectInsideDocumentedRanges(const RiderTruth& t) {
  const auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  const auto& e = t.measurement_error;
  for (const double v :
       {e.thigh_m, e.shank_m, e.crank_to_hip_horizontal_m, e.crank_to_hip_vertical_m}) {
    EXPECT_TRUE(in(v, -0.015, 0.015)) << t.name << ": measurement error " << v;
  }
  EXPECT_TRUE(in(t.trainer.rolling_resistance_scale, 0.7, 1.5)) << t.name;
  EXPECT_TRUE(in(t.trainer.viscous_scale, 0.7, 1.5)) << t.name;
  EXPECT_TRUE(in(t.trainer.inertia_scale, 0.9, 1.1)) << t.name;
  for (const auto& leg : t.physiology.strength) {
    for (const double s : leg) EXPECT_TRUE(in(s, 0.5 * 0.85, 1.3 * 1.15)) << t.name << ": " << s;
  }
  EXPECT_TRUE(in(t.physiology.fes_activation_time_constant_s, 0.07, 0.15)) << t.name;
  EXPECT_TRUE(in(t.physiology.passive_stiffness_scale, 0.7, 2.5)) << t.name;
  EXPECT_TRUE(in(t.physiology.passive_damping_scale, 0.7, 3.0)) << t.name;
  for (const auto& r : t.recruitment) {
    EXPECT_TRUE(in(r.threshold_uC, 3.0, 9.0)) << t.name;
    EXPECT_TRUE(in(r.saturation_uC, 31.0, 40.0)) << t.name;
    EXPECT_FALSE(r.linear);
    // the rig's default maximum (30 uC) lands near, never exactly at, saturation
    const double at_max = fes::devices::recruitedFraction(r, 30.0);
    EXPECT_TRUE(in(at_max, 0.75, 0.997)) << t.name << ": " << at_max;
  }
  EXPECT_TRUE(in(t.transport_delay_s, 0.0, 0.06)) << t.name;
  EXPECT_TRUE(t.fatigue.enabled);
  EXPECT_TRUE(in(t.fatigue.minimum_fitness, 0.1, 0.35)) << t.name;
  EXPECT_TRUE(in(t.fatigue.fatigue_time_s, 15.0, 60.0)) << t.name;
  EXPECT_TRUE(in(t.fatigue.recovery_time_s, 30.0, 90.0)) << t.name;
  const int counts = t.sensor.counts_per_revolution;
  EXPECT_TRUE(counts == 360 || counts == 1024 || counts == 2048 || counts == 4096) << counts;
  EXPECT_TRUE(in(t.sensor.angle_noise_deg, 0.0, 0.5)) << t.name;
  EXPECT_TRUE(in(t.sensor.cadence_noise_rpm, 0.0, 1.0)) << t.name;
  EXPECT_TRUE(in(t.sensor.latency_s, 0.002, 0.02)) << t.name;
  const double period = t.sensor.sample_period_s;
  EXPECT_TRUE(period == 0.002 || period == 0.005 || period == 0.010) << period;
}

TEST(RiderTruth, DrawnRidersAreDeterministicAndInsideTheDocumentedRanges) {
  EXPECT_EQ(fes::devices::drawRider(1234), fes::devices::drawRider(1234));
  EXPECT_NE(fes::devices::drawRider(1234), fes::devices::drawRider(1235));
  // pinned values: the same seed gives the same rider on every platform and build
  const RiderTruth pinned = fes::devices::drawRider(1234);
  std::printf("seed 1234: thigh error %.17g m, delay %.17g s, noise seed %llu\n",
              pinned.measurement_error.thigh_m, pinned.transport_delay_s,
              static_cast<unsigned long long>(pinned.noise_seed));
  EXPECT_NEAR(pinned.measurement_error.thigh_m, 0.013416948498234129, 1e-15);
  EXPECT_NEAR(pinned.transport_delay_s, 0.048587596832406994, 1e-15);
  EXPECT_EQ(pinned.noise_seed, 10690111995501243516ull);
  const fes::Setup measured = defaultSetup();
  double min_strength = 10.0, max_strength = 0.0, min_delay = 1.0, max_delay = 0.0;
  int whole_error = 0;
  for (std::uint64_t seed = 0; seed < 1000; ++seed) {
    const RiderTruth t = fes::devices::drawRider(seed);
    expectInsideDocumentedRanges(t);
    EXPECT_EQ(fes::devices::validateRiderTruth(t), "") << "seed " << seed;
    const auto true_setup = fes::devices::trueSetupOf(measured, t);
    ASSERT_TRUE(true_setup) << true_setup.error();
    EXPECT_EQ(fes::validateSetup(true_setup.value(), "true"), "");
    // the whole error, or (where it would break validation: the default setup's knee is
    // nearly straight at the bottom, so a shorter true leg could not reach the pedal) the
    // same share 1/2^k of every geometry error
    const fes::Setup& ts = true_setup.value();
    const double share = (ts.thigh_m - measured.thigh_m) / t.measurement_error.thigh_m;
    const double k = -std::log2(share);
    EXPECT_NEAR(k, std::round(k), 1e-6) << "seed " << seed;
    EXPECT_TRUE(k > -1e-9 && k < 8.5) << "seed " << seed;
    EXPECT_NEAR(ts.shank_m - measured.shank_m, share * t.measurement_error.shank_m, 1e-12);
    EXPECT_NEAR(ts.crank_to_hip_horizontal_m - measured.crank_to_hip_horizontal_m,
                share * t.measurement_error.crank_to_hip_horizontal_m, 1e-12);
    EXPECT_NEAR(ts.crank_to_hip_vertical_m - measured.crank_to_hip_vertical_m,
                share * t.measurement_error.crank_to_hip_vertical_m, 1e-12);
    if (std::abs(share - 1.0) < 1e-9) ++whole_error;
    for (const auto& leg : t.physiology.strength) {
      for (const double s : leg) {
        min_strength = std::min(min_strength, s);
        max_strength = std::max(max_strength, s);
      }
    }
    min_delay = std::min(min_delay, t.transport_delay_s);
    max_delay = std::max(max_delay, t.transport_delay_s);
  }
  // the draws spread over their ranges, not a corner of them
  std::printf(
      "1000 seeds: strength %.3f-%.3f, delay %.4f-%.4f s; %d with the whole geometry "
      "error on the default setup\n",
      min_strength, max_strength, min_delay, max_delay, whole_error);
  EXPECT_GT(whole_error, 200);
  EXPECT_LT(min_strength, 0.5);
  EXPECT_GT(max_strength, 1.35);
  EXPECT_LT(min_delay, 0.002);
  EXPECT_GT(max_delay, 0.058);
}

TEST(RiderTruth, NamedProfilesAreValidAndSpecsParse) {
  for (const char* name : fes::devices::kRiderProfiles) {
    const auto t = fes::devices::parseRiderSpec(name);
    ASSERT_TRUE(t) << t.error();
    EXPECT_EQ(t->name, name);
    EXPECT_EQ(fes::devices::validateRiderTruth(t.value()), "") << name;
  }
  const auto seeded = fes::devices::parseRiderSpec("1234");
  ASSERT_TRUE(seeded) << seeded.error();
  EXPECT_EQ(seeded.value(), fes::devices::drawRider(1234));
  for (const char* bad : {"strong", "", "-1", "12x", "Typical", "99999999999999999999999"}) {
    const auto r = fes::devices::parseRiderSpec(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().find("allowed: model, typical, weak, spastic, fatigable"),
              std::string::npos)
        << r.error();
  }
  std::printf("%s\n", fes::devices::parseRiderSpec("strong").error().c_str());
  // ":N" keeps the rider and changes only its sensor-noise stream
  const auto restreamed = fes::devices::parseRiderSpec("typical:7");
  ASSERT_TRUE(restreamed) << restreamed.error();
  RiderTruth expected = fes::devices::typicalRider();
  EXPECT_NE(expected.noise_seed, 7u);
  expected.noise_seed = 7;
  EXPECT_EQ(restreamed.value(), expected);
  EXPECT_EQ(fes::devices::parseRiderSpec("1234:3")->noise_seed, 3u);
  for (const char* bad : {"typical:", "typical:x", "typical:-1", "strong:7", ":7"}) {
    const auto r = fes::devices::parseRiderSpec(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().find(bad), std::string::npos) << r.error();
  }
  // the model rider is the measured model
  const RiderTruth model = fes::devices::modelRider();
  EXPECT_EQ(model.physiology, fes::Physiology{});
  EXPECT_FALSE(model.fatigue.enabled);
  EXPECT_EQ(model.transport_delay_s, 0.0);
  EXPECT_EQ(model.sensor, fes::devices::SensorParameters{});
  EXPECT_EQ(fes::devices::trueSetupOf(defaultSetup(), model).value(), defaultSetup());
  // an implausible truth is refused with the field named
  RiderTruth broken = fes::devices::typicalRider();
  broken.recruitment[4].saturation_uC = 2.0;
  EXPECT_NE(fes::devices::validateRiderTruth(broken).find("recruitment[4].saturation_uC"),
            std::string::npos);
  EXPECT_FALSE(VirtualCyclist::create(defaultSetup(), broken));
}

// Steps the rider one physics step at a time under an assisting push and collects, for
// every step, the true unwrapped angle and what the sensor shows.
struct SensorTrace {
  std::vector<double> time_s, true_deg, true_rpm;
  std::vector<std::optional<session::CrankReading>> shown;
};

SensorTrace traceSensor(VirtualCyclist& rider, double seconds) {
  SensorTrace trace;
  rider.startSession(10.0);
  rider.setAssistTorque(8.0);
  const double h = rider.physicsStep_s();
  double unwrapped = rider.trueCrankAngleDeg(), last = unwrapped;
  for (int k = 0; rider.now_s() < seconds; ++k) {
    trace.time_s.push_back(rider.now_s());
    trace.true_deg.push_back(unwrapped);
    trace.true_rpm.push_back(rider.trueCadenceRpm());
    trace.shown.push_back(rider.latest());
    rider.waitUntil(static_cast<double>(k + 1) * h);
    const double now = rider.trueCrankAngleDeg();
    unwrapped += std::remainder(now - last, 360.0);
    last = now;
  }
  return trace;
}

// index of the step at `time_s` (readings are measured on the physics grid)
size_t stepAt(const SensorTrace& trace, double time_s) {
  const auto it = std::lower_bound(trace.time_s.begin(), trace.time_s.end(), time_s - 1e-9);
  return static_cast<size_t>(it - trace.time_s.begin());
}

TEST(VirtualCyclist, SensorQuantisesDelaysAndSamples) {
  RiderTruth truth = fes::devices::typicalRider();
  truth.sensor.angle_noise_deg = 0.0;
  truth.sensor.cadence_noise_rpm = 0.0;
  auto rider = cyclistFor(truth);
  const SensorTrace trace = traceSensor(*rider, 3.0);
  const auto& sensor = truth.sensor;
  const double per_count = 360.0 / sensor.counts_per_revolution;
  const double h = rider->physicsStep_s();
  int checked = 0;
  double max_age = 0.0, min_age = 1.0;
  for (size_t k = 0; k < trace.time_s.size(); ++k) {
    const auto& r = trace.shown[k];
    if (!r) {
      // nothing delivered before the first sample's latency has passed
      EXPECT_LT(trace.time_s[k], sensor.latency_s + 1e-9);
      continue;
    }
    const double age = trace.time_s[k] - r->time_s;
    min_age = std::min(min_age, age);
    max_age = std::max(max_age, age);
    // delivered no earlier than its latency, and the newest such sample
    EXPECT_GE(age, sensor.latency_s - 1e-9);
    EXPECT_LT(age, sensor.latency_s + sensor.sample_period_s + h + 1e-9);
    // whole encoder counts of the true angle when it was measured
    const double counts = r->crank_angle_deg / per_count;
    EXPECT_NEAR(counts, std::round(counts), 1e-6);
    const double true_deg = trace.true_deg[stepAt(trace, r->time_s)];
    const double expected = fes::wrapDegrees(std::floor(true_deg / per_count) * per_count);
    EXPECT_NEAR(std::remainder(r->crank_angle_deg - expected, 360.0), 0.0, 1e-6);
    EXPECT_NEAR(r->cadence_rpm, trace.true_rpm[stepAt(trace, r->time_s)], 1e-9);
    ++checked;
  }
  std::printf("%d readings: age %.2f-%.2f ms (latency %.1f ms, period %.1f ms, step %.3f ms)\n",
              checked, 1e3 * min_age, 1e3 * max_age, 1e3 * sensor.latency_s,
              1e3 * sensor.sample_period_s, 1e3 * h);
  EXPECT_GT(checked, 800);
  EXPECT_GT(trace.true_deg.back() - trace.true_deg.front(), 90.0);  // the crank turned
}

TEST(VirtualCyclist, SensorNoiseHasTheConfiguredSpread) {
  const RiderTruth truth = fes::devices::typicalRider();
  auto rider = cyclistFor(truth);
  const SensorTrace trace = traceSensor(*rider, 20.0);
  const double q = 360.0 / truth.sensor.counts_per_revolution;
  double sum = 0.0, sum_sq = 0.0, c_sum = 0.0, c_sum_sq = 0.0, last_time = -1.0;
  int n = 0;
  for (size_t k = 0; k < trace.time_s.size(); ++k) {
    const auto& r = trace.shown[k];
    if (!r || r->time_s == last_time) continue;  // each reading once
    last_time = r->time_s;
    const size_t at = stepAt(trace, r->time_s);
    const double e = std::remainder(r->crank_angle_deg - trace.true_deg[at], 360.0);
    const double c = r->cadence_rpm - trace.true_rpm[at];
    sum += e;
    sum_sq += e * e;
    c_sum += c;
    c_sum_sq += c * c;
    ++n;
  }
  const double mean = sum / n, sd = std::sqrt(sum_sq / n - mean * mean);
  const double c_mean = c_sum / n, c_sd = std::sqrt(c_sum_sq / n - c_mean * c_mean);
  // Gaussian noise, then floor quantisation: mean -q/2, variance sigma^2 + q^2 / 12
  const double expected_sd = std::sqrt(std::pow(truth.sensor.angle_noise_deg, 2) + q * q / 12.0);
  std::printf(
      "%d readings: angle error mean %.4f deg (expected %.4f), SD %.4f (expected %.4f); "
      "cadence error mean %.3f, SD %.3f RPM (expected %.3f)\n",
      n, mean, -q / 2, sd, expected_sd, c_mean, c_sd, truth.sensor.cadence_noise_rpm);
  EXPECT_GT(n, 3000);
  EXPECT_NEAR(mean, -q / 2, 0.02);
  EXPECT_NEAR(sd, expected_sd, 0.05 * expected_sd);
  EXPECT_NEAR(c_mean, 0.0, 0.05);
  EXPECT_NEAR(c_sd, truth.sensor.cadence_noise_rpm, 0.05 * truth.sensor.cadence_noise_rpm);
  // the same rider twice: the same noise
  auto again = cyclistFor(truth);
  const SensorTrace repeat = traceSensor(*again, 1.0);
  for (size_t k = 0; k < repeat.shown.size(); ++k) {
    ASSERT_EQ(repeat.shown[k].has_value(), trace.shown[k].has_value());
    if (repeat.shown[k]) {
      EXPECT_EQ(repeat.shown[k]->crank_angle_deg, trace.shown[k]->crank_angle_deg);
    }
  }
}

TEST(VirtualCyclist, CommandsReachTheMuscleAfterTheTransportDelay) {
  const RiderTruth truth = fes::devices::typicalRider();  // 25 ms
  auto rider = cyclistFor(truth);
  session::StimulationCommand on;
  on.channels[0] = {100.0, 300.0};
  rider->waitUntil(0.1);
  const double sent_at = rider->now_s();
  ASSERT_TRUE(rider->device().apply(on));
  const double h = rider->physicsStep_s();
  double arrived_at = -1.0;
  while (rider->now_s() < 0.3) {
    rider->waitUntil(rider->now_s() + h);
    if (arrived_at < 0.0 && rider->appliedCommand() == on) arrived_at = rider->now_s();
  }
  std::printf("sent at %.4f s, on the muscle from the step ending %.4f s (delay %.3f s)\n", sent_at,
              arrived_at, truth.transport_delay_s);
  // applied at the first physics step starting at or after sent + delay
  EXPECT_GE(arrived_at - h, sent_at + truth.transport_delay_s - 1e-9);
  EXPECT_LT(arrived_at - h, sent_at + truth.transport_delay_s + h);
  EXPECT_NEAR(rider->appliedIntensity(0), 1.0, 1e-12);
}

TEST(VirtualCyclist, StartSessionAndAssist) {
  auto rider = cyclistFor(fes::devices::modelRider());
  rider->waitUntil(1.0);
  rider->startSession(90.0);
  EXPECT_EQ(rider->now_s(), 0.0);
  EXPECT_NEAR(rider->trueCrankAngleDeg(), 90.0, 1e-9);
  EXPECT_EQ(rider->trueCadenceRpm(), 0.0);
  ASSERT_TRUE(rider->latest());  // the model rider's sensor has no latency
  EXPECT_NEAR(rider->latest()->crank_angle_deg, 90.0, 1e-9);
  EXPECT_EQ(rider->latest()->time_s, 0.0);
  // no stimulation, no push: the crank stays (nearly) where it is
  rider->waitUntil(0.5);
  const double resting = std::abs(rider->trueCadenceRpm());
  // an assisting push turns it forward
  rider->setAssistTorque(10.0);
  rider->waitUntil(1.5);
  const double pushed = rider->trueCadenceRpm();
  std::printf("at rest after 0.5 s: %.3f RPM; after 1 s of a 10 N m push: %.2f RPM\n", resting,
              pushed);
  EXPECT_LT(resting, 3.0);
  EXPECT_GT(pushed, 10.0);
  rider->startSession(0.0);  // a new session takes the push away
  rider->waitUntil(0.5);
  EXPECT_LT(std::abs(rider->trueCadenceRpm()), 3.0);
}

TEST(VirtualCyclist, StopAllZeroesTheOutputAtOnceFromAnyThread) {
  auto rider = cyclistFor(fes::devices::typicalRider());
  session::StimulationCommand on;
  on.channels[1] = {80.0, 300.0};
  ASSERT_TRUE(rider->device().apply(on));
  rider->waitUntil(0.2);
  ASSERT_EQ(rider->appliedCommand(), on);
  const double t = rider->now_s();
  rider->device().stopAll();
  EXPECT_EQ(rider->now_s(), t);  // zero from this very instant, no simulated time passed
  EXPECT_EQ(rider->appliedIntensity(1), 0.0);
  rider->waitUntil(0.3);
  EXPECT_EQ(rider->appliedIntensity(1), 0.0);
  // a command still in flight when the stop came is discarded
  ASSERT_TRUE(rider->device().apply(on));
  rider->device().stopAll();
  rider->waitUntil(0.5);
  EXPECT_EQ(rider->appliedIntensity(1), 0.0);
  // from another thread while the session thread simulates
  ASSERT_TRUE(rider->device().apply(on));
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    rider->device().stopAll();
  });
  rider->waitUntil(60.0);
  stopper.join();
  EXPECT_EQ(rider->appliedIntensity(1), 0.0);
}

TEST(VirtualCyclist, InjectedFailures) {
  const auto pattern = defaultPattern();
  auto rider = cyclistFor(fes::devices::typicalRider());
  rider->injectStaleSensor(1.0);
  rider->injectLinkLoss(2.0);
  rider->injectCrankStall(3.0);
  session::StimulationCommand on;
  on.channels[0] = {100.0, 300.0};
  double last_reading_s = -1.0;
  bool sent_after_loss = false;
  while (rider->now_s() < 2.0 - 1e-9) {
    EXPECT_TRUE(rider->device().apply(on)) << rider->now_s();
    rider->waitUntil(rider->now_s() + kUpdate_s);
    if (const auto r = rider->latest()) last_reading_s = r->time_s;
  }
  EXPECT_LT(last_reading_s, 1.0);  // stale from 1 s: nothing newer arrives
  EXPECT_GT(last_reading_s, 1.0 - 0.05);
  sent_after_loss = rider->device().apply(on);
  EXPECT_FALSE(sent_after_loss);
  rider->waitUntil(rider->now_s() + rider->physicsStep_s());
  EXPECT_EQ(rider->appliedIntensity(0), 0.0);    // the stimulator's own watchdog stopped
  EXPECT_EQ(rider->device().deviceFault(), "");  // a lost link refuses, it reports nothing
  // the stall: ride with the raw device from a new session, jam at 3 s
  rider->clearFailures();
  rider->injectCrankStall(3.0);
  rider->startSession(0.0);
  const Ride ride = ridePattern(*rider, rider->device(), pattern, 5.0);
  const double before = ride.meanRpm(2.0, 3.0), after = ride.meanRpm(3.3, 5.0);
  std::printf(
      "stale sensor: last reading measured at %.4f s; stall: %.2f RPM before, max %.3f "
      "RPM from 0.3 s after\n",
      last_reading_s, before, after);
  EXPECT_GT(before, 20.0);
  for (size_t k = 0; k < ride.time_s.size(); ++k) {
    if (ride.time_s[k] > 3.3) {
      EXPECT_LT(std::abs(ride.true_rpm[k]), 1.0) << ride.time_s[k];
    }
  }
  // cleared: it rides again
  rider->clearFailures();
  rider->startSession(0.0);
  EXPECT_GT(ridePattern(*rider, rider->device(), pattern, 5.0).meanRpm(3.0, 5.0), 20.0);
  // the stimulator's own fault: reported from its time on, and its pulses stop
  rider->startSession(0.0);
  rider->injectDeviceFault(1.0, "electrode off");
  ASSERT_TRUE(rider->device().apply(on));
  rider->waitUntil(0.5);
  EXPECT_EQ(rider->device().deviceFault(), "");
  EXPECT_GT(rider->appliedIntensity(0), 0.0);
  rider->waitUntil(1.0);
  EXPECT_EQ(rider->device().deviceFault(), "electrode off");
  rider->waitUntil(1.0 + rider->physicsStep_s());
  EXPECT_EQ(rider->appliedIntensity(0), 0.0);
  rider->clearFailures();
  EXPECT_EQ(rider->device().deviceFault(), "");
}
}  // namespace
