// The command-lapse watchdog: when the controller stops sending while the last command
// stimulates, its own thread stops the device, whatever the controller's thread is doing.
// Tested by freezing the controller: a thread (and then a real session loop) that stops
// calling send while stimulating. Latencies are wall-clock, measured and printed, and
// asserted only with a generous margin (a loaded 2-core CI machine).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "../support/shipped_resources.h"
#include "safety/command_lapse_watchdog.h"
#include "safety/safety_layer.h"
#include "session/session_runner.h"
#include "virtual_cyclist/virtual_cyclist.h"

namespace {

using fes::devices::CommandLapseWatchdog;
using fes::devices::SafetyLayer;
using fes::devices::StimulatorDevice;
namespace session = fes::session;
using session::StopCause;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// Counts stops and notes when the last one came (any thread), forwarding to an inner
// device when there is one.
class TimingDevice final : public StimulatorDevice {
 public:
  explicit TimingDevice(StimulatorDevice* inner = nullptr) : inner_(inner) {}
  bool apply(const session::StimulationCommand& command) override {
    {
      const std::lock_guard lock(mutex_);
      ++applies_;
      on_ = std::any_of(command.channels.begin(), command.channels.end(),
                        [](const session::ChannelPulse& p) { return p.current_mA > 0.0; });
    }
    return inner_ ? inner_->apply(command) : true;
  }
  void stopAll() override {
    const auto now = Clock::now();
    {
      const std::lock_guard lock(mutex_);
      ++stops_;
      last_stop_ = now;
      stop_times_.push_back(now);
      on_ = false;
    }
    if (inner_) inner_->stopAll();
  }
  std::string describe() const override { return "timing device"; }
  int stops() const {
    const std::lock_guard lock(mutex_);
    return stops_;
  }
  bool on() const {
    const std::lock_guard lock(mutex_);
    return on_;
  }
  Clock::time_point lastStop() const {
    const std::lock_guard lock(mutex_);
    return last_stop_;
  }
  // the first stop at or after `t` (the epoch when none)
  Clock::time_point firstStopAfter(Clock::time_point t) const {
    const std::lock_guard lock(mutex_);
    for (const auto s : stop_times_) {
      if (s >= t) return s;
    }
    return {};
  }

 private:
  StimulatorDevice* inner_;
  mutable std::mutex mutex_;
  int stops_ = 0, applies_ = 0;
  bool on_ = false;
  Clock::time_point last_stop_{};
  std::vector<Clock::time_point> stop_times_;
};

constexpr milliseconds kTimeout{100};
constexpr milliseconds kUpdate{25};

// A controller thread that commands every 25 ms for `alive`, then freezes (sends no more).
// Returns the wall time of its last command.
Clock::time_point controlThenFreeze(CommandLapseWatchdog& watchdog, TimingDevice& device,
                                    milliseconds alive, bool stimulating) {
  Clock::time_point last{};
  std::thread controller([&] {
    const auto start = Clock::now();
    session::StimulationCommand c;
    if (stimulating) c.channels[0] = {40.0, 300.0};
    for (auto t = start; t - start < alive; t += kUpdate) {
      std::this_thread::sleep_until(t);
      device.apply(c);
      watchdog.commandArrived(stimulating);
      last = Clock::now();
    }
  });
  controller.join();
  return last;
}

TEST(CommandLapseWatchdog, StopsOnceWhenTheControllerFreezesWhileStimulating) {
  TimingDevice device;
  std::mutex reasons_mutex;
  std::vector<std::string> reasons;
  CommandLapseWatchdog watchdog(device, kTimeout, [&](const std::string& reason) {
    const std::lock_guard lock(reasons_mutex);
    reasons.push_back(reason);
  });
  std::vector<double> latencies_ms, silences_ms;
  constexpr int kFreezes = 3;
  for (int k = 0; k < kFreezes; ++k) {
    const int stops_before = device.stops();
    const Clock::time_point last = controlThenFreeze(watchdog, device, milliseconds(300), true);
    // 300 ms of commands every 25 ms: no trip while the controller lives
    EXPECT_EQ(device.stops(), stops_before) << "freeze " << k;
    const auto give_up = last + milliseconds(2000);
    while (!watchdog.tripped() && Clock::now() < give_up)
      std::this_thread::sleep_for(milliseconds(1));
    ASSERT_TRUE(watchdog.tripped()) << "freeze " << k;
    ASSERT_EQ(device.stops(), stops_before + 1);
    EXPECT_FALSE(device.on());
    const double silence = ms(device.lastStop() - last);
    const double latency = ms(*watchdog.lastTripLatency());
    silences_ms.push_back(silence);
    latencies_ms.push_back(latency);
    // never before the timeout; generously soon after it (goal: a few ms)
    EXPECT_GE(silence, 100.0 - 0.5);
    EXPECT_LT(silence, 250.0);
    EXPECT_GE(latency, 0.0);
    // once: nothing more while frozen, and a command after the trip does not re-arm
    std::this_thread::sleep_for(milliseconds(150));
    watchdog.commandArrived(true);
    std::this_thread::sleep_for(milliseconds(150));
    EXPECT_EQ(device.stops(), stops_before + 1);
    EXPECT_TRUE(watchdog.tripped());
    watchdog.rearm();
    EXPECT_FALSE(watchdog.tripped());
  }
  {
    const std::lock_guard lock(reasons_mutex);
    ASSERT_EQ(reasons.size(), static_cast<size_t>(kFreezes));
    for (const std::string& r : reasons) {
      EXPECT_EQ(r.rfind("controller stopped sending for ", 0), 0u) << r;
      EXPECT_EQ(r.substr(r.size() - 3), " ms") << r;
      const int n = std::stoi(r.substr(std::string("controller stopped sending for ").size()));
      EXPECT_GE(n, 100) << r;
      EXPECT_LT(n, 250) << r;
    }
  }
  std::sort(latencies_ms.begin(), latencies_ms.end());
  std::sort(silences_ms.begin(), silences_ms.end());
  std::printf(
      "watchdog (timeout 100 ms), %d freezes: deadline -> device stopped median %.2f ms, max "
      "%.2f ms; last command -> stop median %.1f ms, max %.1f ms\n",
      kFreezes, latencies_ms[latencies_ms.size() / 2], latencies_ms.back(),
      silences_ms[silences_ms.size() / 2], silences_ms.back());
}

TEST(CommandLapseWatchdog, NoTripWhileNotStimulatingOrAfterAStop) {
  TimingDevice device;
  CommandLapseWatchdog watchdog(device, kTimeout);
  controlThenFreeze(watchdog, device, milliseconds(200), false);
  std::this_thread::sleep_for(milliseconds(300));  // silent, but nothing was on
  EXPECT_FALSE(watchdog.tripped());
  EXPECT_EQ(device.stops(), 0);
  EXPECT_FALSE(watchdog.lastTripLatency());
  // stimulating, then an explicit "off" command, then silence: nothing to stop
  watchdog.commandArrived(true);
  std::this_thread::sleep_for(milliseconds(20));
  watchdog.commandArrived(false);
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_FALSE(watchdog.tripped());
  EXPECT_EQ(device.stops(), 0);
}

// tripped() is a promise that the device is stopped: seen from another thread, it must
// never run ahead of the device's stopAll() (a slow stop makes the window 50 ms wide).
TEST(CommandLapseWatchdog, TrippedOnlyOnceTheDeviceHasStopped) {
  class SlowStopDevice final : public StimulatorDevice {
   public:
    bool apply(const session::StimulationCommand&) override { return true; }
    void stopAll() override {
      std::this_thread::sleep_for(milliseconds(50));
      stopped_.store(true);
    }
    std::string describe() const override { return "slow-stop device"; }
    std::atomic<bool> stopped_{false};
  } device;
  CommandLapseWatchdog watchdog(device, kTimeout);
  watchdog.commandArrived(true);
  const auto give_up = Clock::now() + milliseconds(2000);
  while (!watchdog.tripped() && Clock::now() < give_up) {
    // never "tripped" with the stop still under way
    std::this_thread::sleep_for(milliseconds(1));
  }
  ASSERT_TRUE(watchdog.tripped());
  EXPECT_TRUE(device.stopped_.load());
  ASSERT_TRUE(watchdog.lastTripLatency());
  EXPECT_GE(ms(*watchdog.lastTripLatency()), 50.0 - 0.5);  // the latency includes the stop
}

// --- the safety layer's watchdog under a real session loop ----------------------------

// The virtual cyclist paced to the wall clock, as a real rig's session runs (and the
// wizard's real-time rig): waitUntil simulates up to t, then sleeps until t has passed.
class PacedClock final : public session::SessionClock {
 public:
  explicit PacedClock(fes::devices::VirtualCyclist& rider) : rider_(rider) {}
  double now_s() const override { return rider_.now_s(); }
  void waitUntil(double time_s) override {
    rider_.waitUntil(time_s);
    std::this_thread::sleep_until(start_ + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(time_s)));
  }
  void restart() { start_ = Clock::now(); }

 private:
  fes::devices::VirtualCyclist& rider_;
  Clock::time_point start_ = Clock::now();
};

struct PacedRig {
  std::unique_ptr<fes::devices::VirtualCyclist> rider;
  std::unique_ptr<TimingDevice> device;
  std::unique_ptr<PacedClock> clock;
  std::unique_ptr<SafetyLayer> layer;
  PacedRig() {
    rider = fes::devices::VirtualCyclist::create(fes::testing::shippedDefaultSetup(),
                                                 fes::devices::typicalRider())
                .value();
    device = std::make_unique<TimingDevice>(&rider->device());
    clock = std::make_unique<PacedClock>(*rider);
    auto made = SafetyLayer::create(*device, *rider, *clock,
                                    fes::devices::limitsFromSettings({}, "settings").value());
    EXPECT_TRUE(made) << made.error();
    layer = std::move(made).value();
    EXPECT_TRUE(layer->startWatchdog(kTimeout));
  }
  // a session in real time; the controller freezes for `freeze` once, at the first update
  // from `freeze_at_s` on whose command stimulates (its session time in *froze_at_s)
  session::Recording ride(double seconds, double freeze_at_s, milliseconds freeze,
                          Clock::time_point* froze_at, double* froze_at_s = nullptr) {
    rider->startSession(0.0);
    layer->reset();
    clock->restart();
    session::RigPorts ports{rider.get(), layer.get(), clock.get(), rider.get()};
    session::SessionOptions options;
    options.seconds = seconds;
    bool frozen = false;
    options.progress = [&](double time_s, double) {
      const auto& on = layer->lastSent().channels;
      const bool stimulating =
          std::any_of(on.begin(), on.end(), [](const session::ChannelPulse& p) {
            return p.current_mA > 0.0 && p.pulse_width_us > 0.0;
          });
      if (!frozen && time_s >= freeze_at_s && stimulating) {
        frozen = true;
        if (froze_at_s) *froze_at_s = time_s;
        *froze_at = Clock::now();
        std::this_thread::sleep_for(freeze);  // the loop hangs: no send, no check
      }
    };
    return session::runSession(fes::testing::shippedDefaultPattern(), "frozen", {}, options, ports);
  }
};

TEST(SafetyLayerWatchdog, AFrozenSessionLoopIsStoppedAndTheLapseRecorded) {
  PacedRig rig;
  ASSERT_NE(rig.layer->watchdog(), nullptr);
  // a live real-time session: 1.5 s of paced 25-ms updates never trip it
  Clock::time_point unused{};
  const auto live = rig.ride(1.5, 1e9, milliseconds(0), &unused);
  EXPECT_FALSE(live.stopped_by_safety) << live.stop_reason;
  EXPECT_EQ(live.samples.size(), 61u);
  // the loop hangs 400 ms at 0.7 s while stimulating: the watchdog stops the device
  const int stops_before = rig.device->stops();
  Clock::time_point froze_at{};
  double froze_at_s = -1.0;
  const auto rec = rig.ride(1.5, 0.7, milliseconds(400), &froze_at, &froze_at_s);
  ASSERT_TRUE(rig.layer->watchdog()->tripped());
  EXPECT_EQ(rig.layer->fault(), StopCause::controller_lapse);
  EXPECT_GT(rig.device->stops(), stops_before);
  // the session ends at its next send, with the cause recorded
  EXPECT_TRUE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_reason.rfind("controller lapse: controller stopped sending for ", 0), 0u)
      << rec.stop_reason;
  EXPECT_EQ(rec.stop_cause, session::StopCause::controller_lapse);
  ASSERT_GE(froze_at_s, 0.7);
  // the update it froze in, then the refused next one (nothing applied)
  EXPECT_NEAR(rec.samples.back().time_s, froze_at_s + 0.025, 1e-9);
  for (const double i : rec.samples.back().stimulation_right) EXPECT_EQ(i, 0.0);
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    EXPECT_EQ(rig.rider->appliedCommand().channels[c].current_mA, 0.0) << c;
  }
  const double stop_after_freeze = ms(rig.device->firstStopAfter(froze_at) - froze_at);
  const double latency = ms(*rig.layer->watchdog()->lastTripLatency());
  std::printf(
      "session loop frozen at %.3f s while stimulating: device stopped %.1f ms after the "
      "freeze (timeout 100 ms; %.2f ms after the deadline); recorded \"%s\"\n",
      froze_at_s, stop_after_freeze, latency, rec.stop_reason.c_str());
  EXPECT_LT(stop_after_freeze, 250.0);
  // reset rearms: the next session rides, and a second freeze trips again
  const auto again = rig.ride(1.0, 0.3, milliseconds(300), &froze_at, &froze_at_s);
  EXPECT_TRUE(again.stopped_by_safety);
  EXPECT_EQ(rig.layer->fault(), StopCause::controller_lapse);
  EXPECT_NEAR(again.samples.back().time_s, froze_at_s + 0.025, 1e-9);
}

TEST(SafetyLayerWatchdog, InvalidTimeoutIsRefused) {
  PacedRig rig;
  const auto r = rig.layer->startWatchdog(milliseconds(0));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("watchdog timeout = 0 ms"), std::string::npos) << r.error();
  rig.layer->stopWatchdog();
  EXPECT_EQ(rig.layer->watchdog(), nullptr);
}

}  // namespace
