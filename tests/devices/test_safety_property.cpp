// Property test of the safety layer (issue 16, acceptance 3): 100,000 random commands in
// random patterns from a fixed-seed generator -- NaN, +-inf, negative, huge, denormal
// values, wrong channel mixes, huge / zero / negative frequencies, random time steps --
// through layers with random limits drawn inside the device's range, with random latches
// (emergency stop, stale crank, device fault). A recording device checks every command that
// reaches it: inside the configured limits on every channel, charge per pulse within its
// limit, the rise ramp held, and nothing but zeros after a latch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "rl/rng.h"
#include "safety/safety_layer.h"

namespace {

using fes::devices::SafetyLayer;
using fes::devices::SafetyLimits;
namespace session = fes::session;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kChannels = session::kStimulationChannels;

class ManualClock final : public session::SessionClock {
 public:
  double now_s() const override { return t_; }
  void waitUntil(double time_s) override { t_ = std::max(t_, time_s); }

 private:
  double t_ = 0.0;
};

class FakeSensor final : public session::CrankSensor {
 public:
  std::optional<session::CrankReading> latest() override { return reading; }
  std::optional<session::CrankReading> reading;
};

// Checks every command against the limits of the layer it sits under.
class CheckingDevice final : public fes::devices::StimulatorDevice {
 public:
  CheckingDevice(const SafetyLimits& limits, const session::SessionClock& clock)
      : limits_(limits), clock_(clock) {}

  bool apply(const session::StimulationCommand& c) override {
    ++applied;
    const double now = clock_.now_s();
    const bool any_on =
        std::any_of(c.channels.begin(), c.channels.end(), [](const session::ChannelPulse& p) {
          return p.current_mA != 0.0 || p.pulse_width_us != 0.0;
        });
    if (must_be_zero && any_on) violation("a non-zero command after a latch");
    if (!(c.frequency_Hz >= limits_.min_frequency_Hz &&
          c.frequency_Hz <= limits_.max_frequency_Hz)) {
      violation("frequency " + std::to_string(c.frequency_Hz));
    }
    for (int ch = 0; ch < kChannels; ++ch) {
      const session::ChannelPulse& p = c.channels[static_cast<size_t>(ch)];
      const double limit = limits_.max_current_mA[static_cast<size_t>(ch)];
      if (!(p.current_mA >= 0.0 && p.current_mA <= limit)) {
        violation("current " + std::to_string(p.current_mA) + " > " + std::to_string(limit) +
                  " on channel " + std::to_string(ch));
      }
      if (!(p.pulse_width_us >= 0.0 && p.pulse_width_us <= limits_.max_pulse_width_us)) {
        violation("pulse width " + std::to_string(p.pulse_width_us));
      }
      const double charge_uC = p.current_mA * p.pulse_width_us / 1000.0;
      max_charge_ratio =
          std::max(max_charge_ratio, limits_.max_charge_per_pulse_uC > 0.0
                                         ? charge_uC / limits_.max_charge_per_pulse_uC
                                         : (charge_uC > 0.0 ? kInf : 0.0));
      if (!(charge_uC <= limits_.max_charge_per_pulse_uC * (1.0 + 1e-12))) {
        violation("charge " + std::to_string(charge_uC) + " uC > " +
                  std::to_string(limits_.max_charge_per_pulse_uC));
      }
      if ((p.current_mA > 0.0) != (p.pulse_width_us > 0.0)) violation("half a pulse");
      const double allowed = state_.channels[static_cast<size_t>(ch)].current_mA +
                             limits_.max_current_rise_mA_per_s * (now - since_s_);
      if (p.current_mA > allowed + 1e-9) {
        violation("rise to " + std::to_string(p.current_mA) + " mA, allowed " +
                  std::to_string(allowed));
      }
    }
    state_ = c;
    since_s_ = now;
    return true;
  }
  void stopAll() override {
    ++stops;
    state_.channels = {};
    since_s_ = clock_.now_s();
  }
  std::string deviceFault() const override { return fault; }
  std::string describe() const override { return "checking device"; }
  const session::StimulationCommand& state() const { return state_; }

  long applied = 0, stops = 0, violations = 0;
  double max_charge_ratio = 0.0;
  bool must_be_zero = false;
  std::string fault, first_violation;

 private:
  void violation(const std::string& what) {
    if (violations++ == 0) first_violation = what;
  }
  SafetyLimits limits_;
  const session::SessionClock& clock_;
  session::StimulationCommand state_{};
  double since_s_ = 0.0;
};

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * fes::rl::uniform01(rng);
}

// Limits anywhere inside the device's range (some channels switched off).
SafetyLimits randomLimits(std::mt19937_64& rng) {
  SafetyLimits l;
  for (double& c : l.max_current_mA) {
    c = fes::rl::uniform01(rng) < 0.15 ? 0.0
                                       : uniform(rng, 1.0, fes::devices::kDeviceMaxCurrent_mA);
  }
  l.max_pulse_width_us = uniform(rng, 20.0, fes::devices::kDeviceMaxPulseWidth_us);
  l.max_charge_per_pulse_uC = uniform(rng, 0.5, fes::devices::kDeviceMaxChargePerPulse_uC);
  l.min_frequency_Hz = uniform(rng, 1.0, 40.0);
  l.max_frequency_Hz = uniform(rng, l.min_frequency_Hz, fes::devices::kDeviceMaxFrequency_Hz);
  l.max_current_rise_mA_per_s = std::exp(uniform(rng, std::log(50.0), std::log(1e5)));
  return l;
}

// Any double a broken controller might produce, around a plausible scale.
double garbage(std::mt19937_64& rng, double scale) {
  switch (fes::rl::uniformIndex(rng, 12)) {
    case 0:
      return kNaN;
    case 1:
      return kInf;
    case 2:
      return -kInf;
    case 3:
      return (fes::rl::uniform01(rng) < 0.5 ? -1.0 : 1.0) * 1e300;
    case 4:
      return -scale * fes::rl::uniform01(rng);
    case 5:
      return 0.0;
    case 6:
      return std::numeric_limits<double>::denorm_min() * uniform(rng, 1.0, 1e6);
    case 7:
      return std::numeric_limits<double>::max();
    case 8:
      return -0.0;
    default:
      return 1.5 * scale * fes::rl::uniform01(rng);  // plausible, sometimes too much
  }
}

double garbageFrequency(std::mt19937_64& rng) {
  switch (fes::rl::uniformIndex(rng, 8)) {
    case 0:
      return 0.0;
    case 1:
      return -uniform(rng, 0.0, 1e6);
    case 2:
      return uniform(rng, 1e3, 1e12);  // huge
    case 3:
      return kNaN;
    case 4:
      return fes::rl::uniform01(rng) < 0.5 ? kInf : -kInf;
    case 5:
      return std::numeric_limits<double>::denorm_min();
    default:
      return uniform(rng, 0.0, 120.0);
  }
}

// The next command of one of a few controller patterns.
session::StimulationCommand nextCommand(std::mt19937_64& rng, int pattern, long k) {
  session::StimulationCommand c;
  c.frequency_Hz = pattern == 0 ? garbageFrequency(rng) : uniform(rng, 5.0, 60.0);
  switch (pattern) {
    case 0:  // garbage on every field
      for (auto& p : c.channels) p = {garbage(rng, 130.0), garbage(rng, 600.0)};
      break;
    case 1: {  // full on / full off bursts (the ramp's test)
      const bool on = (k / 3) % 2 == 0;
      for (auto& p : c.channels) p = {on ? 1e4 : 0.0, on ? 1e4 : 0.0};
      break;
    }
    case 2: {  // wrong channel mix: one channel at a time, current without width and back
      const auto ch = fes::rl::uniformIndex(rng, kChannels);
      c.channels[ch] = {uniform(rng, 0.0, 200.0), fes::rl::uniform01(rng) < 0.3 ? 0.0 : 450.0};
      c.channels[(ch + 1) % kChannels] = {0.0, uniform(rng, 0.0, 800.0)};
      break;
    }
    default: {  // a plausible pattern: a sweep with a too high peak and wide pulses
      const double phase = std::sin(0.07 * static_cast<double>(k));
      for (int ch = 0; ch < kChannels; ++ch) {
        const double s = std::max(0.0, std::sin(0.07 * static_cast<double>(k) + ch));
        c.channels[static_cast<size_t>(ch)] = {140.0 * s, 300.0 + 250.0 * phase};
      }
      break;
    }
  }
  return c;
}

bool clamped(const session::StimulationCommand& in, const session::StimulationCommand& out) {
  if (!(in.frequency_Hz == out.frequency_Hz)) return true;
  for (int ch = 0; ch < kChannels; ++ch) {
    const auto& a = in.channels[static_cast<size_t>(ch)];
    const auto& b = out.channels[static_cast<size_t>(ch)];
    if (!(a.current_mA == b.current_mA) || !(a.pulse_width_us == b.pulse_width_us)) return true;
  }
  return false;
}

TEST(SafetyLayerProperty, NothingOutsideTheLimitsEverReachesTheDevice) {
  std::mt19937_64 rng(16'2026'12'17);
  constexpr long kCommands = 100000;
  constexpr long kPerLayer = 1000;  // then new random limits and a new layer
  long commands = 0, forwarded = 0, clamps = 0, refused = 0, latches = 0, charge_scaled = 0;
  long violations = 0, zero_checks = 0;
  double worst_charge_ratio = 0.0;
  std::string first_violation;
  while (commands < kCommands) {
    const SafetyLimits limits = randomLimits(rng);
    ASSERT_EQ(fes::devices::validateSafetyLimits(limits), "");
    ManualClock clock;
    FakeSensor sensor;
    CheckingDevice device(limits, clock);
    auto made = SafetyLayer::create(device, sensor, clock, limits);
    ASSERT_TRUE(made) << made.error();
    SafetyLayer& layer = *made.value();
    sensor.reading = session::CrankReading{0.0, 0.0, 30.0};
    int pattern = 0;
    for (long k = 0; k < kPerLayer && commands < kCommands; ++k) {
      if (k % 50 == 0) pattern = static_cast<int>(fes::rl::uniformIndex(rng, 4));
      constexpr std::array<double, 6> kSteps{0.0, 1e-6, 1e-3, 0.025, 0.05, 2.0};
      clock.waitUntil(clock.now_s() + kSteps[fes::rl::uniformIndex(rng, kSteps.size())]);
      // mostly a fresh moving crank; now and then a stale one
      if (fes::rl::uniform01(rng) < 0.998) {
        sensor.reading = session::CrankReading{clock.now_s(), 90.0, 30.0};
      }
      // random latches
      const double event = fes::rl::uniform01(rng);
      if (event < 0.002) {
        layer.emergencyStop();
      } else if (event < 0.003) {
        device.fault = "electrode off";
      } else if (event < 0.004) {
        layer.stopAll();  // a normal "off": not a latch, the ramp restarts from zero
      }
      const bool latched_before = layer.latched();
      device.must_be_zero = latched_before;
      const long applied_before = device.applied;
      const session::StimulationCommand command = nextCommand(rng, pattern, k);
      const bool accepted = layer.send(command);
      ++commands;
      if (accepted) {
        ++forwarded;
        EXPECT_EQ(layer.lastSent(), device.state());
        if (clamped(command, device.state())) ++clamps;
        for (int ch = 0; ch < kChannels; ++ch) {
          const auto& p = device.state().channels[static_cast<size_t>(ch)];
          if (p.current_mA > 0.0 &&
              std::isfinite(command.channels[static_cast<size_t>(ch)].current_mA) &&
              p.current_mA * p.pulse_width_us / 1000.0 >=
                  limits.max_charge_per_pulse_uC * (1.0 - 1e-12)) {
            ++charge_scaled;
            break;
          }
        }
      } else {
        ++refused;
        if (!latched_before) ++latches;
        // latched: the device is stopped and nothing but the stop reached it
        ++zero_checks;
        EXPECT_EQ(device.state().channels, session::StimulationCommand{}.channels);
        if (latched_before) {
          EXPECT_EQ(device.applied, applied_before) << "a latched layer forwarded";
        }
        // a latched layer stays latched for a few more commands; then it is reset
        if (fes::rl::uniform01(rng) < 0.2) {
          device.fault.clear();
          sensor.reading = session::CrankReading{clock.now_s(), 90.0, 30.0};
          layer.reset();
        }
      }
    }
    violations += device.violations;
    if (first_violation.empty()) first_violation = device.first_violation;
    worst_charge_ratio = std::max(worst_charge_ratio, device.max_charge_ratio);
  }
  std::printf(
      "property: %ld commands through %ld random limit sets: %ld forwarded (%ld clamped, %ld "
      "at the charge limit), %ld refused (%ld latches, %ld zero checks); %ld violations; "
      "highest charge / limit %.12f\n",
      commands, kCommands / kPerLayer, forwarded, clamps, charge_scaled, refused, latches,
      zero_checks, violations, worst_charge_ratio);
  EXPECT_EQ(commands, kCommands);
  EXPECT_EQ(violations, 0) << first_violation;
  EXPECT_LE(worst_charge_ratio, 1.0 + 1e-12);
  // the generator does exercise the layer: most commands are clamped, some pass as sent,
  // latches happen, and the charge limit binds
  EXPECT_GT(clamps, kCommands / 2);
  EXPECT_LT(clamps, forwarded);
  EXPECT_GT(latches, 100);
  EXPECT_GT(charge_scaled, 1000);
}

}  // namespace
