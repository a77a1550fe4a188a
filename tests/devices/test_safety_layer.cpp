// The safety layer between every controller and every stimulator: garbage never reaches
// the device outside its limits (current, width, frequency, charge per pulse), the rise
// ramp holds, and the emergency stop, stale crank data, a stalled crank, a lost device and
// a device's own fault stop it and latch until reset. The limits come from the rider's
// settings (limitsFromSettings) and can only be lower than the device's range. Latencies are
// measured in simulated time (asserted) and wall-clock time (printed only).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "../support/shipped_resources.h"
#include "rl/rng.h"
#include "safety/safety_layer.h"
#include "virtual_cyclist/virtual_cyclist.h"

namespace {

using fes::devices::SafetyLayer;
using fes::devices::SafetyLimits;
namespace session = fes::session;
using session::StopCause;
using Clock = std::chrono::steady_clock;

constexpr double kUpdate_s = 0.025;
constexpr double kInf = std::numeric_limits<double>::infinity();

class ManualClock final : public session::SessionClock {
 public:
  double now_s() const override { return t_.load(); }
  void waitUntil(double time_s) override { t_ = std::max(t_.load(), time_s); }

 private:
  std::atomic<double> t_ = 0.0;  // read by the device from an e-stop thread
};

class FakeSensor final : public session::CrankSensor {
 public:
  std::optional<session::CrankReading> latest() override { return reading; }
  std::optional<session::CrankReading> reading;
};

// A device that checks every command it receives against the limits and the ramp, and
// records when it was stopped (session clock and wall clock). Thread-safe, like a driver.
class RecordingDevice final : public fes::devices::StimulatorDevice {
 public:
  RecordingDevice(const SafetyLimits& limits, const session::SessionClock& clock)
      : limits_(limits), clock_(clock) {}

  std::string describe() const override { return "recording device"; }
  std::string deviceFault() const override {
    std::lock_guard lock(mutex_);
    return fault;
  }

  bool apply(const session::StimulationCommand& c) override {
    std::lock_guard lock(mutex_);
    ++sends;
    const double now = clock_.now_s();
    bool resumed = false;
    if (!(c.frequency_Hz >= limits_.min_frequency_Hz &&
          c.frequency_Hz <= limits_.max_frequency_Hz)) {
      violation("frequency " + std::to_string(c.frequency_Hz));
    }
    for (int ch = 0; ch < session::kStimulationChannels; ++ch) {
      const session::ChannelPulse& p = c.channels[ch];
      if (!(p.current_mA >= 0.0 && p.current_mA <= limits_.max_current_mA[ch])) {
        violation("current " + std::to_string(p.current_mA) + " on channel " + std::to_string(ch));
      }
      if (!(p.pulse_width_us >= 0.0 && p.pulse_width_us <= limits_.max_pulse_width_us)) {
        violation("pulse width " + std::to_string(p.pulse_width_us));
      }
      if (!(p.current_mA * p.pulse_width_us / 1000.0 <=
            limits_.max_charge_per_pulse_uC * (1.0 + 1e-12))) {
        violation("charge " + std::to_string(p.current_mA * p.pulse_width_us / 1000.0) + " uC");
      }
      const double allowed =
          state_.channels[ch].current_mA + limits_.max_current_rise_mA_per_s * (now - since_s_);
      if (p.current_mA > allowed + 1e-9) {
        if (last_event_was_stop && stopped_by_other_thread) {
          resumed = true;  // a command already on its way when an e-stop came
        } else {
          violation("rise to " + std::to_string(p.current_mA) + " mA, allowed " +
                    std::to_string(allowed));
        }
      }
    }
    if (resumed) ++resumed_after_stop;
    state_ = c;
    since_s_ = now;
    last_event_was_stop = false;
    return accept;
  }

  void stopAll() override {
    const auto wall = Clock::now();
    std::lock_guard lock(mutex_);
    ++stops;
    stop_wall = wall;
    stop_clock_s = clock_.now_s();
    state_.channels = {};
    since_s_ = clock_.now_s();
    last_event_was_stop = true;
  }

  session::StimulationCommand state() {
    std::lock_guard lock(mutex_);
    return state_;
  }

  bool accept = true;
  std::string fault;                                 // what deviceFault() reports (under the mutex)
  std::atomic<bool> stopped_by_other_thread{false};  // set by the test's e-stop thread
  long sends = 0, stops = 0, violations = 0, resumed_after_stop = 0;
  std::string first_violation;
  Clock::time_point stop_wall{};
  double stop_clock_s = -1.0;
  bool last_event_was_stop = false;

 private:
  void violation(const std::string& what) {
    if (violations++ == 0) first_violation = what;
  }
  SafetyLimits limits_;
  const session::SessionClock& clock_;
  mutable std::mutex mutex_;
  session::StimulationCommand state_{};
  double since_s_ = 0.0;
};

struct Bench {
  ManualClock clock;
  FakeSensor sensor;
  SafetyLimits limits;
  std::unique_ptr<RecordingDevice> device;
  std::unique_ptr<SafetyLayer> layer;

  explicit Bench(const SafetyLimits& l = {}) : limits(l) {
    device = std::make_unique<RecordingDevice>(limits, clock);
    auto created = SafetyLayer::create(*device, sensor, clock, limits);
    EXPECT_TRUE(created) << created.error();
    layer = std::move(created).value();
    freshReading(30.0);
  }
  void freshReading(double cadence_rpm) {
    sensor.reading = session::CrankReading{clock.now_s(), 90.0, cadence_rpm};
  }
  // moves the clock on with a fresh, moving crank reading
  void advance(double dt_s, double cadence_rpm = 30.0) {
    clock.waitUntil(clock.now_s() + dt_s);
    freshReading(cadence_rpm);
  }
};

session::StimulationCommand uniform(double current_mA, double width_us = 300.0,
                                    double frequency_Hz = 40.0) {
  session::StimulationCommand c;
  c.frequency_Hz = frequency_Hz;
  for (auto& p : c.channels) p = {current_mA, width_us};
  return c;
}

// Any double a broken controller might produce.
double garbage(std::mt19937_64& rng, double scale) {
  switch (fes::rl::uniformIndex(rng, 10)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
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
      return std::numeric_limits<double>::denorm_min();
    case 7:
      return std::numeric_limits<double>::max();
    default:
      return 1.5 * scale * fes::rl::uniform01(rng);  // plausible, sometimes too much
  }
}

TEST(SafetyLayer, GarbageNeverReachesTheDeviceOutsideItsLimits) {
  SafetyLimits limits;
  limits.max_current_mA = {40, 60, 0, 100, 126, 80};  // per channel, one switched off
  limits.max_pulse_width_us = 350.0;
  limits.min_frequency_Hz = 20.0;
  limits.max_frequency_Hz = 45.0;
  limits.max_current_rise_mA_per_s = 1500.0;
  Bench bench(limits);
  std::mt19937_64 rng(20240611);
  constexpr long kCommands = 100000;
  long stimulating = 0;
  for (long n = 0; n < kCommands; ++n) {
    session::StimulationCommand c;
    c.frequency_Hz = garbage(rng, 60.0);
    for (auto& p : c.channels) p = {garbage(rng, 130.0), garbage(rng, 600.0)};
    constexpr std::array<double, 5> kSteps{0.0, 1e-4, 0.025, 0.05, 10.0};
    bench.advance(kSteps[fes::rl::uniformIndex(rng, kSteps.size())]);
    ASSERT_TRUE(bench.layer->send(c)) << bench.layer->stopReason();
    ASSERT_EQ(bench.layer->lastSent(), bench.device->state());
    if (bench.device->state().channels[3].current_mA > 0.0) ++stimulating;
  }
  std::printf("%ld garbage commands: %ld forwarded, %ld violations, %ld with channel 3 on\n",
              kCommands, bench.device->sends, bench.device->violations, stimulating);
  EXPECT_EQ(bench.device->sends, kCommands);
  EXPECT_EQ(bench.device->violations, 0) << bench.device->first_violation;
  EXPECT_GT(stimulating, kCommands / 20);  // plausible values do get through
}

TEST(SafetyLayer, ClampsEachValueAsDocumented) {
  Bench bench;
  bench.advance(10.0);  // a long time since the last command: the ramp allows everything
  session::StimulationCommand c = uniform(50.0);
  c.channels[0] = {std::nan(""), 300.0};
  c.channels[1] = {1e9, 300.0};    // -> 126 mA
  c.channels[2] = {80.0, 900.0};   // -> 500 us
  c.channels[3] = {80.0, -300.0};  // no pulse width: no pulse at all
  c.channels[4] = {-kInf, 300.0};  // -> 0
  c.channels[5] = {kInf, 300.0};   // infinity carries no meaning: 0
  c.frequency_Hz = 400.0;          // -> 50 Hz
  ASSERT_TRUE(bench.layer->send(c));
  const auto& s = bench.layer->lastSent();
  EXPECT_EQ(s.channels[0], (session::ChannelPulse{0.0, 0.0}));
  EXPECT_EQ(s.channels[1], (session::ChannelPulse{126.0, 300.0}));
  EXPECT_EQ(s.channels[2], (session::ChannelPulse{80.0, 500.0}));
  EXPECT_EQ(s.channels[3], (session::ChannelPulse{0.0, 0.0}));
  EXPECT_EQ(s.channels[4], (session::ChannelPulse{0.0, 0.0}));
  EXPECT_EQ(s.channels[5], (session::ChannelPulse{0.0, 0.0}));
  EXPECT_EQ(s.frequency_Hz, 50.0);
  EXPECT_EQ(bench.layer->lastApplied(), s);
  // a malformed frequency: no pulses at all, at the lowest frequency
  bench.advance(kUpdate_s);
  ASSERT_TRUE(bench.layer->send(uniform(50.0, 300.0, std::nan(""))));
  EXPECT_EQ(bench.layer->lastSent(), uniform(0.0, 0.0, 10.0));
  bench.advance(kUpdate_s);
  ASSERT_TRUE(bench.layer->send(uniform(50.0, 300.0, 2.0)));  // too low: clamped up
  EXPECT_EQ(bench.layer->lastSent().frequency_Hz, 10.0);
}

// The default ramp: a channel switched fully on reaches 100 mA in two 25 ms updates; a
// switch off is immediate.
TEST(SafetyLayer, RampLimitsRisesNotFalls) {
  Bench bench;
  std::vector<double> currents;
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(bench.layer->send(uniform(100.0)));
    currents.push_back(bench.device->state().channels[0].current_mA);
    bench.advance(kUpdate_s);
  }
  ASSERT_TRUE(bench.layer->send(uniform(0.0)));
  currents.push_back(bench.device->state().channels[0].current_mA);
  std::printf("0 -> 100 mA at 25 ms updates: %.1f %.1f %.1f %.1f, off: %.1f mA\n", currents[0],
              currents[1], currents[2], currents[3], currents[4]);
  // the first command right after arming has had no time to rise
  EXPECT_EQ(currents, (std::vector<double>{0.0, 50.0, 100.0, 100.0, 0.0}));
}

TEST(SafetyLayer, EmergencyStopIsImmediateAndLatches) {
  Bench bench;
  std::vector<double> latency_us;
  for (int repeat = 0; repeat < 1000; ++repeat) {
    bench.advance(1.0);
    ASSERT_TRUE(bench.layer->send(uniform(60.0)));
    ASSERT_GT(bench.device->state().channels[0].current_mA, 0.0);
    const double now = bench.clock.now_s();
    const auto before = Clock::now();
    bench.layer->emergencyStop();
    latency_us.push_back(
        std::chrono::duration<double, std::micro>(bench.device->stop_wall - before).count());
    // zero at the same instant of session time
    ASSERT_EQ(bench.device->stop_clock_s, now);
    ASSERT_EQ(bench.device->state().channels, session::StimulationCommand{}.channels);
    ASSERT_EQ(bench.layer->fault(), StopCause::emergency_stop);
    // latched: nothing reaches the device until reset
    const long sends = bench.device->sends;
    bench.advance(kUpdate_s);
    ASSERT_FALSE(bench.layer->send(uniform(60.0)));
    ASSERT_FALSE(bench.layer->check());
    ASSERT_EQ(bench.device->sends, sends);
    ASSERT_EQ(bench.layer->stopReason(), "emergency stop");
    ASSERT_EQ(bench.layer->stopCause(), session::StopCause::emergency_stop);
    bench.layer->reset();
    ASSERT_EQ(bench.layer->fault(), StopCause::none);
  }
  std::sort(latency_us.begin(), latency_us.end());
  std::printf(
      "emergencyStop() -> device stopped: median %.2f us, max %.2f us (wall clock, 1000 "
      "stops); 0 ms of session time\n",
      latency_us[latency_us.size() / 2], latency_us.back());
}

// An emergency stop from another thread while the session thread keeps sending: the
// device always ends stopped. A command already being forwarded at that instant may
// reach it just after the stop, and is stopped again by the same send() (counted).
TEST(SafetyLayer, EmergencyStopFromAnotherThreadWins) {
  long resumed = 0;
  for (int round = 0; round < 200; ++round) {
    Bench bench;
    std::atomic<bool> go{false};
    std::thread stopper([&] {
      while (!go.load()) std::this_thread::yield();
      for (int spin = 0; spin < round * 50; ++spin) std::this_thread::yield();
      bench.device->stopped_by_other_thread = true;
      bench.layer->emergencyStop();
    });
    go = true;
    bool refused = false;
    for (int k = 0; k < 20000 && !refused; ++k) {
      bench.advance(0.001);
      refused = !bench.layer->send(uniform(60.0));
    }
    stopper.join();
    ASSERT_FALSE(bench.layer->send(uniform(60.0)));
    EXPECT_TRUE(bench.device->last_event_was_stop) << "round " << round;
    EXPECT_EQ(bench.device->state().channels[0].current_mA, 0.0);
    EXPECT_EQ(bench.device->violations, 0) << bench.device->first_violation;
    EXPECT_LE(bench.device->resumed_after_stop, 1);
    resumed += bench.device->resumed_after_stop;
  }
  std::printf(
      "200 e-stops from another thread: the device ended stopped every time; %ld "
      "times a command in flight arrived after the stop and was stopped again\n",
      resumed);
}

TEST(SafetyLayer, StaleOrMissingCrankDataStops) {
  {
    Bench bench;
    bench.sensor.reading.reset();  // nothing arrived yet: counts from arming
    bench.clock.waitUntil(0.09);
    EXPECT_TRUE(bench.layer->send(uniform(10.0)));
    bench.clock.waitUntil(0.11);
    EXPECT_FALSE(bench.layer->send(uniform(10.0)));
    EXPECT_EQ(bench.layer->fault(), StopCause::stale_crank_data);
  }
  {
    Bench bench;
    bench.advance(1.0);
    bench.clock.waitUntil(1.1);  // exactly the timeout: still fresh
    EXPECT_TRUE(bench.layer->check());
    bench.clock.waitUntil(1.1001);  // the watchdog alone, with no send
    EXPECT_FALSE(bench.layer->check());
    EXPECT_EQ(bench.layer->stopReason(), "stale crank data");
    EXPECT_EQ(bench.layer->stopCause(), session::StopCause::stale_crank_data);
    EXPECT_EQ(bench.device->stop_clock_s, 1.1001);
  }
  for (const auto& bad :
       {session::CrankReading{5.0, 90.0, 30.0},  // from the future
        session::CrankReading{0.0, 90.0, std::nan("")}, session::CrankReading{0.0, kInf, 30.0}}) {
    Bench bench;
    bench.sensor.reading = bad;
    EXPECT_FALSE(bench.layer->send(uniform(10.0)));
    EXPECT_EQ(bench.layer->fault(), StopCause::stale_crank_data);
  }
}

TEST(SafetyLayer, StallRuleTripsAfterFourSecondsOfStimulatingAStillCrank) {
  Bench bench;
  bench.advance(0.0, 0.0);
  // not stimulating: a still crank is fine for any time
  for (int k = 0; k < 400; ++k) {
    ASSERT_TRUE(bench.layer->send(uniform(0.0)));
    bench.advance(kUpdate_s, 0.0);
  }
  // stimulating a still crank (1.9 RPM < 2): trips once more than 4 s have passed
  const double start = bench.clock.now_s();
  double tripped_at = -1.0;
  while (tripped_at < 0.0 && bench.clock.now_s() < start + 10.0) {
    if (!bench.layer->send(uniform(60.0))) tripped_at = bench.clock.now_s();
    bench.advance(kUpdate_s, 1.9);
  }
  std::printf("stall: tripped %.3f s after stimulation of a still crank began\n",
              tripped_at - start);
  EXPECT_EQ(bench.layer->fault(), StopCause::crank_stall);
  EXPECT_EQ(bench.layer->stopCause(), session::StopCause::crank_stall);
  EXPECT_GT(tripped_at - start, 4.0);
  EXPECT_LE(tripped_at - start, 4.0 + kUpdate_s + 1e-9);
  // latched until reset, even once the crank moves again
  bench.advance(kUpdate_s, 30.0);
  EXPECT_FALSE(bench.layer->send(uniform(60.0)));
  // moving at 2.1 RPM (or backwards) is not a stall
  bench.layer->reset();
  for (int k = 0; k < 400; ++k) {
    bench.advance(kUpdate_s, k % 2 == 0 ? 2.1 : -5.0);
    ASSERT_TRUE(bench.layer->send(uniform(60.0))) << k;
  }
}

TEST(SafetyLayer, LostDeviceStopsAndLatches) {
  Bench bench;
  ASSERT_TRUE(bench.layer->send(uniform(20.0)));
  bench.device->accept = false;
  bench.advance(kUpdate_s);
  EXPECT_FALSE(bench.layer->send(uniform(20.0)));
  EXPECT_EQ(bench.layer->fault(), StopCause::lost_device);
  EXPECT_EQ(bench.layer->stopCause(), session::StopCause::lost_device);
  EXPECT_TRUE(bench.device->last_event_was_stop);
  bench.device->accept = true;  // the device is back, but the latch holds
  bench.advance(kUpdate_s);
  EXPECT_FALSE(bench.layer->send(uniform(20.0)));
  bench.layer->reset();
  bench.advance(kUpdate_s);
  EXPECT_TRUE(bench.layer->send(uniform(20.0)));
  EXPECT_GT(bench.device->state().channels[0].current_mA, 0.0);
}

TEST(SafetyLayer, InvalidLimitsAreRefusedWithTheFieldNamed) {
  ManualClock clock;
  FakeSensor sensor;
  RecordingDevice device({}, clock);
  SafetyLimits l;
  l.max_current_mA[4] = 200.0;
  auto r = SafetyLayer::create(device, sensor, clock, l);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(),
            "safety limits: max_current_mA[left hamstrings] = 200 is outside the allowed range "
            "[0, 126] mA");
  l = {};
  l.max_frequency_Hz = 5.0;
  EXPECT_NE(fes::devices::validateSafetyLimits(l).find("max_frequency_Hz = 5"), std::string::npos);
  l = {};
  l.stale_sensor_timeout_s = std::nan("");
  EXPECT_NE(fes::devices::validateSafetyLimits(l, "rig.json")
                .find("rig.json: stale_sensor_timeout_s = NaN"),
            std::string::npos);
  EXPECT_EQ(fes::devices::validateSafetyLimits({}), "");
}

// The charge limit keeps the pulse width and scales the current down.
TEST(SafetyLayer, ChargePerPulseScalesTheCurrentDown) {
  SafetyLimits limits;
  limits.max_charge_per_pulse_uC = 20.0;
  Bench bench(limits);
  bench.advance(10.0);
  session::StimulationCommand c = uniform(100.0, 400.0);  // 40 uC
  c.channels[1] = {40.0, 400.0};                          // 16 uC: untouched
  c.channels[2] = {126.0, 500.0};                         // 63 uC -> 40 mA
  ASSERT_TRUE(bench.layer->send(c));
  const auto& s = bench.layer->lastSent();
  EXPECT_DOUBLE_EQ(s.channels[0].current_mA, 50.0);
  EXPECT_EQ(s.channels[0].pulse_width_us, 400.0);
  EXPECT_EQ(s.channels[1], (session::ChannelPulse{40.0, 400.0}));
  EXPECT_DOUBLE_EQ(s.channels[2].current_mA, 40.0);
  EXPECT_EQ(s.channels[2].pulse_width_us, 500.0);
  EXPECT_EQ(bench.device->violations, 0) << bench.device->first_violation;
}

TEST(SafetyLayer, DeviceFaultStopsAndLatchesWithItsText) {
  Bench bench;
  ASSERT_TRUE(bench.layer->send(uniform(20.0)));
  bench.advance(kUpdate_s);
  ASSERT_TRUE(bench.layer->send(uniform(40.0)));
  ASSERT_GT(bench.device->state().channels[0].current_mA, 0.0);
  bench.device->fault = "electrode off (channel 1)";
  const long sends = bench.device->sends;
  bench.advance(kUpdate_s);
  EXPECT_FALSE(bench.layer->send(uniform(40.0)));
  EXPECT_EQ(bench.device->sends, sends);  // polled before forwarding
  EXPECT_EQ(bench.layer->fault(), StopCause::device_fault);
  EXPECT_EQ(bench.layer->stopReason(), "device fault: electrode off (channel 1)");
  EXPECT_EQ(bench.layer->stopCause(), session::StopCause::device_fault);
  EXPECT_TRUE(bench.device->last_event_was_stop);
  EXPECT_EQ(bench.device->state().channels, session::StimulationCommand{}.channels);
  // the device's fault clears, the latch holds until reset; check() polls it as well
  bench.device->fault.clear();
  EXPECT_FALSE(bench.layer->send(uniform(40.0)));
  bench.layer->reset();
  EXPECT_EQ(bench.layer->stopReason(), "");
  EXPECT_EQ(bench.layer->stopCause(), session::StopCause::none);
  bench.advance(kUpdate_s);
  EXPECT_TRUE(bench.layer->check());
  bench.device->fault = "stimulator's own stop button";
  EXPECT_FALSE(bench.layer->check());
  EXPECT_EQ(bench.layer->stopReason(), "device fault: stimulator's own stop button");
  // a device held by its emergency stop is an emergency stop, not a fault: the same latch
  // whether the device's report or the bus's e-stop message arrives first
  bench.device->fault.clear();
  bench.layer->reset();
  bench.advance(kUpdate_s);
  ASSERT_TRUE(bench.layer->send(uniform(40.0)));
  bench.device->fault = fes::devices::kDeviceEmergencyStop;
  EXPECT_FALSE(bench.layer->check());
  EXPECT_EQ(bench.layer->fault(), StopCause::emergency_stop);
  EXPECT_EQ(bench.layer->stopReason(), "emergency stop: reported by the stimulator");
  EXPECT_EQ(bench.layer->stopCause(), session::StopCause::emergency_stop);
  EXPECT_TRUE(bench.device->last_event_was_stop);
}

TEST(SafetyLimits, FromTheRidersSettings) {
  session::StimulationSettings settings;
  settings.max_current_mA = {60, 45, 0, 70, 50, 30};
  settings.pulse_width_us = 250.0;
  settings.frequency_Hz = 35.0;
  const auto limits = fes::devices::limitsFromSettings(settings, "rig.json");
  ASSERT_TRUE(limits) << limits.error();
  EXPECT_EQ(limits->max_current_mA, settings.max_current_mA);
  EXPECT_EQ(limits->max_pulse_width_us, 250.0);
  EXPECT_EQ(limits->min_frequency_Hz, 10.0);
  EXPECT_EQ(limits->max_frequency_Hz, 35.0);
  EXPECT_DOUBLE_EQ(limits->max_charge_per_pulse_uC, 70.0 * 250.0 / 1000.0);  // 17.5 uC
  EXPECT_EQ(limits->stale_sensor_timeout_s, SafetyLimits{}.stale_sensor_timeout_s);
  EXPECT_EQ(fes::devices::checkSettingsWithinLimits(settings, limits.value(), "rig.json"), "");
  // a frequency below the default window's lower end moves it down
  settings.frequency_Hz = 8.0;
  EXPECT_EQ(fes::devices::limitsFromSettings(settings, "rig.json")->min_frequency_Hz, 8.0);
  // half the charge the device maxima would let through: the finding this closes
  const auto defaults = fes::devices::limitsFromSettings({}, "defaults").value();
  EXPECT_DOUBLE_EQ(defaults.max_charge_per_pulse_uC, 30.0);
  EXPECT_LT(defaults.max_charge_per_pulse_uC, 0.5 * fes::devices::kDeviceMaxChargePerPulse_uC);
  // settings beyond the device are refused, naming the field and the range
  settings.max_current_mA[3] = 140.0;
  const auto refused = fes::devices::limitsFromSettings(settings, "rig.json");
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error(),
            "rig.json: max_current_mA[left quadriceps] = 140 is outside the allowed range [0, "
            "126] mA (the stimulator's range)");
  settings.max_current_mA[3] = 70.0;
  settings.pulse_width_us = std::nan("");
  EXPECT_NE(fes::devices::limitsFromSettings(settings, "rig.json").error().find("pulse_width_us"),
            std::string::npos);
  settings.pulse_width_us = 250.0;
  settings.frequency_Hz = 150.0;
  EXPECT_NE(fes::devices::limitsFromSettings(settings, "rig.json")
                .error()
                .find("frequency_Hz = 150 is outside the allowed range [1, 100]"),
            std::string::npos);
  // settings above given limits are named with the limit
  session::StimulationSettings stronger;
  stronger.max_current_mA[0] = 110.0;
  EXPECT_EQ(fes::devices::checkSettingsWithinLimits(stronger, defaults, "run"),
            "run: max_current_mA[right quadriceps] = 110 mA exceeds the safety limit 100 mA");
  // limits can only be lowered below the device's range
  SafetyLimits above;
  above.max_charge_per_pulse_uC = 70.0;
  EXPECT_EQ(fes::devices::validateSafetyLimits(above),
            "safety limits: max_charge_per_pulse_uC = 70 is outside the allowed range [0, 63] "
            "uC");
  above = {};
  above.max_pulse_width_us = 600.0;
  EXPECT_NE(fes::devices::validateSafetyLimits(above).find("max_pulse_width_us = 600"),
            std::string::npos);
}

// --- with the virtual cyclist --------------------------------------------------------

fes::Setup defaultSetup() { return fes::testing::shippedDefaultSetup(); }

fes::Pattern defaultPattern() { return fes::testing::shippedDefaultPattern(); }

struct Rig {
  std::unique_ptr<fes::devices::VirtualCyclist> rider;
  std::unique_ptr<SafetyLayer> layer;
  // by default the limits of the settings the rides use (commandFor({}): 100 mA, 300 us)
  explicit Rig(const fes::devices::RiderTruth& truth,
               const SafetyLimits& limits =
                   fes::devices::limitsFromSettings({}, "default settings").value()) {
    auto c = fes::devices::VirtualCyclist::create(defaultSetup(), truth);
    EXPECT_TRUE(c) << c.error();
    rider = std::move(c).value();
    auto l = SafetyLayer::create(rider->device(), *rider, *rider, limits);
    EXPECT_TRUE(l) << l.error();
    layer = std::move(l).value();
  }
};

struct SafeRide {
  double stopped_at_s = -1.0;  // session time of the first refused send, or -1
  double last_reading_s = -1.0;
  double mean_rpm = 0.0;       // true cadence, second half
  double first_2rpm_s = -1.0;  // when the true cadence first reached 2 RPM
};

// A pattern controller through the ports: read, send through the layer, wait 25 ms; ends
// at the first refused command.
SafeRide ride(Rig& rig, const fes::Pattern& pattern, double seconds, double assist_s = 0.0) {
  SafeRide out;
  if (assist_s > 0.0) rig.rider->setAssistTorque(10.0);
  double sum = 0.0;
  int n = 0;
  const long updates = std::lround(seconds / kUpdate_s);
  for (long k = 0; k < updates; ++k) {
    std::array<double, fes::kMuscleGroupCount> right{}, left{};
    if (const auto r = rig.rider->latest()) {
      out.last_reading_s = r->time_s;
      const double theta = r->crank_angle_deg * std::numbers::pi / 180.0;
      for (int g = 0; g < fes::kMuscleGroupCount; ++g) {
        right[g] = pattern.rightIntensity(static_cast<fes::MuscleGroup>(g), theta);
        left[g] = pattern.leftIntensity(static_cast<fes::MuscleGroup>(g), theta);
      }
    }
    if (!rig.layer->send(session::commandFor({}, right, left))) {
      out.stopped_at_s = rig.rider->now_s();
      break;
    }
    rig.rider->waitUntil(static_cast<double>(k + 1) * kUpdate_s);
    if (rig.rider->now_s() >= assist_s - 1e-9) rig.rider->setAssistTorque(0.0);
    if (out.first_2rpm_s < 0.0 && rig.rider->trueCadenceRpm() >= 2.0) {
      out.first_2rpm_s = rig.rider->now_s();
    }
    if (k >= updates / 2) {
      sum += rig.rider->trueCadenceRpm();
      ++n;
    }
  }
  out.mean_rpm = n > 0 ? sum / n : 0.0;
  return out;
}

TEST(SafetyLayerWithVirtualCyclist, StaleSensorStopsWithinTimeoutPlusOneUpdate) {
  const auto pattern = defaultPattern();
  double worst = 0.0;
  for (const auto& truth : {fes::devices::typicalRider(), fes::devices::drawRider(1),
                            fes::devices::drawRider(2), fes::devices::drawRider(3)}) {
    for (const double inject_s : {3.0, 3.0123, 4.51}) {
      Rig rig(truth);
      rig.rider->injectStaleSensor(inject_s);
      const SafeRide r = ride(rig, pattern, 8.0);
      const double latency = r.stopped_at_s - inject_s;
      worst = std::max(worst, latency);
      std::printf("%-8s stale from %.4f s: stopped at %.4f s (+%.1f ms; data %.1f ms old)\n",
                  truth.name.c_str(), inject_s, r.stopped_at_s, 1e3 * latency,
                  1e3 * (r.stopped_at_s - r.last_reading_s));
      EXPECT_EQ(rig.layer->fault(), StopCause::stale_crank_data);
      EXPECT_GT(latency, 0.0);
      EXPECT_LE(latency, 0.125 + 1e-9);
      // not before the data really was older than the timeout
      EXPECT_GT(r.stopped_at_s - r.last_reading_s, 0.100);
      EXPECT_EQ(rig.rider->appliedCommand().channels, session::StimulationCommand{}.channels);
    }
  }
  std::printf("worst stale-sensor stop: %.1f ms after the sensor went silent (limit 125 ms)\n",
              1e3 * worst);
}

TEST(SafetyLayerWithVirtualCyclist, EmergencyStopZeroesTheMusclesAtOnce) {
  const auto pattern = defaultPattern();
  Rig rig(fes::devices::typicalRider());
  ride(rig, pattern, 2.0);
  ASSERT_FALSE(rig.layer->latched());
  const double t = rig.rider->now_s();
  const auto before = Clock::now();
  rig.layer->emergencyStop();
  const double wall_us = std::chrono::duration<double, std::micro>(Clock::now() - before).count();
  EXPECT_EQ(rig.rider->now_s(), t);
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    EXPECT_EQ(rig.rider->appliedIntensity(c), 0.0);
  }
  rig.rider->waitUntil(t + 1.0);
  EXPECT_FALSE(rig.layer->send(session::commandFor({}, {1, 1, 1}, {1, 1, 1})));
  rig.rider->waitUntil(t + 1.1);
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    EXPECT_EQ(rig.rider->appliedIntensity(c), 0.0);
  }
  std::printf(
      "virtual cyclist: emergencyStop() returned after %.2f us wall; muscles at 0 from "
      "t = %.4f s (0 ms session time)\n",
      wall_us, t);
}

TEST(SafetyLayerWithVirtualCyclist, StallAndLostDevice) {
  const auto pattern = defaultPattern();
  {
    Rig rig(fes::devices::typicalRider());
    rig.rider->injectCrankStall(3.0);
    const SafeRide r = ride(rig, pattern, 12.0);
    std::printf("crank jammed at 3 s: stopped at %.3f s (%s)\n", r.stopped_at_s,
                rig.layer->stopReason().c_str());
    EXPECT_EQ(rig.layer->fault(), StopCause::crank_stall);
    EXPECT_GT(r.stopped_at_s, 3.0 + 4.0);
    EXPECT_LT(r.stopped_at_s, 3.0 + 4.0 + 0.3);
  }
  {
    Rig rig(fes::devices::typicalRider());
    rig.rider->injectLinkLoss(2.0);
    const SafeRide r = ride(rig, pattern, 5.0);
    std::printf("link lost at 2 s: stopped at %.3f s (%s)\n", r.stopped_at_s,
                rig.layer->stopReason().c_str());
    EXPECT_EQ(rig.layer->fault(), StopCause::lost_device);
    EXPECT_NEAR(r.stopped_at_s, 2.0, kUpdate_s);
    rig.rider->clearFailures();  // the link is back; the latch still holds
    EXPECT_FALSE(rig.layer->send(session::commandFor({}, {1, 0, 0}, {})));
    rig.layer->reset();
    EXPECT_TRUE(rig.layer->send(session::commandFor({}, {1, 0, 0}, {})));
  }
}

// Sessions start from a standstill: the stall rule must not trip on a normal start, and
// the default ramp must barely change the ride.
TEST(SafetyLayerWithVirtualCyclist, NormalStartsDoNotTripAndTheRampBarelyChangesTheRide) {
  const auto pattern = defaultPattern();
  for (const auto& truth : {fes::devices::typicalRider(), fes::devices::weakRider(),
                            fes::devices::spasticRider(), fes::devices::fatigableRider()}) {
    for (const double start_deg : {0.0, 100.0, 230.0}) {
      Rig rig(truth);
      rig.rider->startSession(start_deg);
      rig.layer->reset();
      // the weak rider cannot start from 100 deg on its own (below): a helper pushes
      const double assist_s = truth.name == "weak" && start_deg == 100.0 ? 1.0 : 0.0;
      const SafeRide r = ride(rig, pattern, 10.0, assist_s);
      std::printf("%-9s from %5.1f deg: 2 RPM after %.3f s, mean %.2f RPM, %s\n",
                  truth.name.c_str(), start_deg, r.first_2rpm_s, r.mean_rpm,
                  rig.layer->latched() ? rig.layer->stopReason().c_str() : "no stop");
      EXPECT_FALSE(rig.layer->latched()) << truth.name << " from " << start_deg;
      EXPECT_LT(r.first_2rpm_s, 2.0);
    }
  }
  // a crank the rider cannot move at all is what the stall rule is for
  Rig stuck(fes::devices::weakRider());
  stuck.rider->startSession(100.0);
  stuck.layer->reset();
  const SafeRide r = ride(stuck, pattern, 10.0);
  std::printf("weak from 100.0 deg without a push: never reaches 2 RPM, stopped at %.3f s (%s)\n",
              r.stopped_at_s, stuck.layer->stopReason().c_str());
  EXPECT_EQ(stuck.layer->fault(), StopCause::crank_stall);
  // 4 s after the first stimulation (a backward rock above 2 RPM restarts the timer)
  EXPECT_GT(r.stopped_at_s, 4.0);
  EXPECT_LT(r.stopped_at_s, 5.0);
  // the model rider with and without the layer: the ramp is the only difference
  Rig rig(fes::devices::modelRider());
  const double with_layer = ride(rig, pattern, 10.0).mean_rpm;
  // a 100 A/s ramp is no ramp at 25 ms updates
  SafetyLimits no_ramp;
  no_ramp.max_current_rise_mA_per_s = 1e5;
  Rig unramped(fes::devices::modelRider(), no_ramp);
  const double without = ride(unramped, pattern, 10.0).mean_rpm;
  std::printf(
      "model rider, default pattern: %.3f RPM with the 2000 mA/s ramp, %.3f RPM "
      "without\n",
      with_layer, without);
  // The ramp reaches 100 mA 50 ms after each window opens, in a window of ~400 ms at
  // 55-60 RPM: it costs a few per cent of the window's force. Measured: 0.79 RPM (1.4 %)
  // before unstimulated muscles lost their active floor force, 1.40 RPM (2.5 %) since.
  EXPECT_NEAR(with_layer, without, 0.035 * without);
}

}  // namespace
