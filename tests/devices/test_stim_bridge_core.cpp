// The stim bridge's core over the pty fake RehaStim1 (fake_rehastim.h) and the real
// serial driver: commands forwarded, the device's update stream kept going between
// commands, and stimulation stopped by the bridge itself when the controller's commands
// lapse (latency from the lapse deadline to the stop byte at the device measured and
// printed), when a command is outside the bridge's limits, or when the device fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "fake_rehastim.h"
#include "rehastim/rehastim_stimulator.h"
#include "rehastim/stim_bridge_core.h"

namespace {

namespace session = fes::session;
using fes::devices::RehaStimStimulator;
using fes::devices::StimBridgeConfig;
using fes::devices::StimBridgeCore;
using namespace fes::testing;  // the fake, configFor, its Clock, ms, sm and chrono literals

session::StimulationCommand quadriceps(double current_mA) {
  session::StimulationCommand c;
  c.channels[session::channelOf(0, fes::MuscleGroup::quadriceps)] = {current_mA, 300.0};
  c.frequency_Hz = 40.0;
  return c;
}

struct Rig {
  FakeRehaStim fake;
  std::unique_ptr<RehaStimStimulator> stimulator;
  std::unique_ptr<StimBridgeCore> bridge;
  explicit Rig(StimBridgeConfig config = {}) {
    auto opened = RehaStimStimulator::open(configFor(fake));
    EXPECT_TRUE(opened) << opened.error();
    if (!opened) return;
    stimulator = std::move(opened).value();
    auto created = StimBridgeCore::create(*stimulator, config);
    EXPECT_TRUE(created) << created.error();
    if (created) bridge = std::move(created).value();
  }
  size_t packets(sm::CommandKind kind) const {
    const auto got = fake.received();
    return static_cast<size_t>(std::count_if(
        got.begin(), got.end(), [kind](const auto& r) { return r.frame.kind == kind; }));
  }
};

TEST(StimBridgeCore, KeepsTheUpdateStreamGoingBetweenCommands) {
  StimBridgeConfig config;
  config.update_period = 10ms;
  config.lapse_timeout = 100ms;
  Rig rig(config);
  ASSERT_TRUE(rig.bridge);
  // the controller sends every 50 ms for 0.5 s; the device must see an update every ~10 ms
  const auto t0 = Clock::now();
  for (int i = 0; i < 10; ++i) {
    rig.bridge->onCommand(quadriceps(40.0 + 2 * i));
    std::this_thread::sleep_until(t0 + (i + 1) * 50ms);
  }
  rig.bridge->onCommand(session::StimulationCommand{});  // off: a stop, then silence
  ASSERT_TRUE(rig.fake.waitFor(1, 1000ms));
  std::this_thread::sleep_for(150ms);  // longer than the lapse timeout: no trip when off
  const auto got = rig.fake.received();
  std::vector<double> gaps_ms;
  Clock::time_point previous{};
  size_t updates = 0;
  for (const auto& r : got) {
    if (r.frame.kind != sm::CommandKind::update) continue;
    if (updates++ > 0) gaps_ms.push_back(ms(r.at - previous));
    previous = r.at;
  }
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.front().frame.kind, sm::CommandKind::init);
  EXPECT_EQ(got.back().frame.bytes, sm::Bytes{0xC0});
  EXPECT_EQ(rig.packets(sm::CommandKind::init), 1u);  // same channel list throughout
  std::sort(gaps_ms.begin(), gaps_ms.end());
  ASSERT_GT(gaps_ms.size(), 10u);
  std::printf("keep-alive: %zu updates for 10 commands in 0.5 s, gap median %.1f ms, max %.1f ms\n",
              updates, gaps_ms[gaps_ms.size() / 2], gaps_ms.back());
  EXPECT_GE(updates, 25u);           // 50 expected; generous for a loaded box
  EXPECT_LT(gaps_ms.back(), 100.0);  // never as long as the lapse timeout
  const auto status = rig.bridge->status();
  EXPECT_EQ(status.stop_reason, "");
  EXPECT_FALSE(status.stimulating);
  EXPECT_EQ(status.commands_received, 11);
  EXPECT_TRUE(rig.fake.violations().empty()) << rig.fake.violations().front();
}

TEST(StimBridgeCore, StopsByItselfWhenTheControllerFallsSilent) {
  StimBridgeConfig config;
  config.update_period = 25ms;
  config.lapse_timeout = 100ms;
  Rig rig(config);
  ASSERT_TRUE(rig.bridge);
  Clock::time_point last_command;
  for (int i = 0; i < 8; ++i) {  // 200 ms of a healthy 25 ms controller, then it freezes
    last_command = Clock::now();
    rig.bridge->onCommand(quadriceps(60.0));
    std::this_thread::sleep_for(25ms);
  }
  // the stop byte must arrive after the 100 ms lapse deadline, by itself
  const auto until = Clock::now() + 1000ms;
  std::optional<Clock::time_point> stop_at;
  while (Clock::now() < until && !stop_at) {
    for (const auto& r : rig.fake.received()) {
      if (r.frame.bytes == sm::Bytes{0xC0}) stop_at = r.at;
    }
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(stop_at) << "no stop after the controller fell silent";
  const double after_deadline_ms = ms(*stop_at - (last_command + 100ms));
  const auto status = rig.bridge->status();
  ASSERT_TRUE(status.last_lapse_latency);
  std::printf(
      "lapse -> stop: 0xC0 at the device %.2f ms after the 100 ms deadline "
      "(watchdog's own: deadline -> stopAll returned %.3f ms)\n",
      after_deadline_ms, ms(*status.last_lapse_latency));
  EXPECT_GE(after_deadline_ms, -1.0);   // not before the controller was really late
  EXPECT_LT(after_deadline_ms, 300.0);  // generous (loaded CI box); typical ~1 ms
  EXPECT_EQ(status.stop_reason.rfind("controller lapse: controller stopped sending for ", 0), 0u)
      << status.stop_reason;
  EXPECT_FALSE(rig.fake.stimulating());

  // a lapsed controller is not re-admitted by just sending again
  std::this_thread::sleep_for(30ms);  // the callback's second stop byte has arrived
  const size_t before = rig.fake.count();
  rig.bridge->onCommand(quadriceps(60.0));
  std::this_thread::sleep_for(60ms);
  EXPECT_EQ(rig.fake.count(), before);
  EXPECT_EQ(rig.bridge->status().commands_dropped, 1);
  // re-admitted: a new init and updates again
  rig.bridge->rearm();
  rig.bridge->onCommand(quadriceps(60.0));
  ASSERT_TRUE(rig.fake.waitFor(before + 2, 1000ms));
  const auto got = rig.fake.received();
  EXPECT_EQ(got[before].frame.kind, sm::CommandKind::init);
  EXPECT_EQ(got[before + 1].frame.kind, sm::CommandKind::update);
  EXPECT_EQ(rig.bridge->status().stop_reason, "");
}

TEST(StimBridgeCore, ACommandOutsideTheLimitsStopsInsteadOfBeingClamped) {
  StimBridgeConfig config;
  config.max_current_mA = 80.0;
  Rig rig(config);
  ASSERT_TRUE(rig.bridge);
  rig.bridge->onCommand(quadriceps(60.0));
  ASSERT_TRUE(rig.fake.waitFor(2, 1000ms));
  rig.bridge->onCommand(quadriceps(90.0));
  ASSERT_TRUE(rig.fake.waitFor(3, 1000ms));
  std::this_thread::sleep_for(30ms);
  const auto got = rig.fake.received();
  EXPECT_EQ(got.back().frame.bytes, sm::Bytes{0xC0});
  for (const auto& r : got) {
    if (const auto* u =
            r.frame.command ? std::get_if<sm::UpdateFields>(&*r.frame.command) : nullptr) {
      for (const auto& c : u->channels) EXPECT_LE(c.current_mA, 80);
    }
  }
  EXPECT_EQ(rig.bridge->status().stop_reason,
            "command refused: channel 0 current = 90.000000 mA is outside [0, 80.000000] mA");
  auto bad = quadriceps(60.0);
  bad.frequency_Hz = 0.0;
  rig.bridge->rearm();
  rig.bridge->onCommand(bad);
  EXPECT_EQ(rig.bridge->status().stop_reason,
            "command refused: frequency = 0.000000 Hz is outside [10.000000, 100.000000] Hz");
  EXPECT_EQ(fes::devices::validateStimBridgeConfig(StimBridgeConfig{25ms, 20ms}),
            "stim bridge: lapse_timeout = 20 ms is outside (update_period, 5000] ms");
}

TEST(StimBridgeCore, ADeviceErrorStopsAndSaysWhy) {
  Rig rig;
  ASSERT_TRUE(rig.bridge);
  rig.fake.answer(sm::CommandKind::update, Answer::error);
  rig.bridge->onCommand(quadriceps(60.0));
  const auto until = Clock::now() + 1000ms;
  while (Clock::now() < until && rig.bridge->status().stop_reason.empty()) {
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(rig.bridge->status().stop_reason,
            "device fault: RehaStim1 on " + rig.fake.slavePath() +
                ": error acknowledgement of the update (byte 0x40)");
  ASSERT_TRUE(rig.fake.waitFor(3, 1000ms));
  EXPECT_EQ(rig.fake.received()[2].frame.bytes, sm::Bytes{0xC0});
}

}  // namespace
