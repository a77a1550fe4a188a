// The RehaStim1 driver end to end over a pseudo-terminal: the fake stimulator of
// fake_rehastim.h on the master side checks every packet and answers (or not); the driver
// opens the slave as it would /dev/ttyUSB0. The update round trip, the acknowledgement
// timeout and the stop's delivery are measured and printed; only generous bounds are
// asserted (a loaded 2-core CI box).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "fake_rehastim.h"
#include "rehastim/rehastim_stimulator.h"
#include "rehastim/sciencemode1_codec.h"
#include "rehastim/serial_port.h"

namespace {

namespace session = fes::session;
using fes::devices::RehaStimConfig;
using fes::devices::RehaStimPulse;
using fes::devices::RehaStimStimulator;
using fes::devices::SerialPort;
using namespace fes::testing;  // the fake, configFor, its Clock, ms, sm and chrono literals

// Right quadriceps 60 mA 300 us, left hamstrings 41 mA 250 us, 40 Hz.
session::StimulationCommand twoChannels() {
  session::StimulationCommand c;
  c.channels[session::channelOf(0, fes::MuscleGroup::quadriceps)] = {60.0, 300.0};
  c.channels[session::channelOf(1, fes::MuscleGroup::hamstrings)] = {41.0, 250.0};
  c.frequency_Hz = 40.0;
  return c;
}

TEST(RehaStimSerial, DevicePulsesRoundDownToTheDeviceSteps) {
  using fes::devices::toDevicePulse;
  EXPECT_EQ(toDevicePulse({41.0, 250.0}), (RehaStimPulse{40, 250}));
  EXPECT_EQ(toDevicePulse({41.99, 250.9}), (RehaStimPulse{40, 250}));
  EXPECT_EQ(toDevicePulse({42.0, 20.0}), (RehaStimPulse{42, 20}));
  EXPECT_EQ(toDevicePulse({127.0, 500.0}), (RehaStimPulse{126, 500}));
  EXPECT_EQ(toDevicePulse({300.0, 900.0}), (RehaStimPulse{126, 500}));
  EXPECT_EQ(toDevicePulse({1.9, 300.0}), (RehaStimPulse{0, 0}));  // below one step: no pulse
  EXPECT_EQ(toDevicePulse({60.0, 19.9}), (RehaStimPulse{0, 0}));  // below 20 us: no pulse
  EXPECT_EQ(toDevicePulse({0.0, 0.0}), (RehaStimPulse{0, 0}));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(toDevicePulse({nan, 300.0}));
  EXPECT_FALSE(toDevicePulse({60.0, inf}));
  EXPECT_FALSE(toDevicePulse({-1.0, 300.0}));
  // never above the command, whatever it is
  for (double i = 0.0; i <= 140.0; i += 0.37) {
    for (double w = 0.0; w <= 600.0; w += 3.1) {
      const auto p = toDevicePulse({i, w}).value();
      ASSERT_LE(p.current_mA, i);
      ASSERT_LE(p.pulse_width_us, w);
      ASSERT_EQ(p.current_mA % 2, 0);
      ASSERT_TRUE(p.pulse_width_us == 0 || (p.pulse_width_us >= 20 && p.pulse_width_us <= 500));
      ASSERT_EQ(p.current_mA == 0, p.pulse_width_us == 0);
    }
  }
}

TEST(RehaStimSerial, ConfigAndPortErrorsNameTheFieldOrPath) {
  RehaStimConfig config;
  config.port_path = "/dev/ttyUSB_nonexistent_17";
  auto missing = RehaStimStimulator::open(config);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().rfind("RehaStim1: /dev/ttyUSB_nonexistent_17: cannot open: ", 0), 0u)
      << missing.error();
  EXPECT_EQ(SerialPort::open("/dev/null").error(), "/dev/null: not a serial port (not a terminal)");
  config.channel_map = {1, 2, 3, 4, 5, 9};
  EXPECT_EQ(fes::devices::validateRehaStimConfig(config),
            "RehaStim1: channel_map[5] = 9 is outside [0, 8] (0 = not wired)");
  config.channel_map = {1, 2, 3, 1, 5, 6};
  EXPECT_EQ(fes::devices::validateRehaStimConfig(config),
            "RehaStim1: channel_map[3] = 1: that RehaStim channel is already mapped");
  config.channel_map = {1, 2, 3, 4, 5, 6};
  config.ack_timeout = 0ms;
  EXPECT_EQ(fes::devices::validateRehaStimConfig(config),
            "RehaStim1: ack_timeout = 0 ms is outside [1, 10000] ms");
}

TEST(RehaStimSerial, PseudoTerminalOpensAs115200_8N2) {
  FakeRehaStim fake;
  auto port = SerialPort::open(fake.slavePath());
  ASSERT_TRUE(port) << port.error();
  EXPECT_TRUE(port.value().isPseudoTerminal());
  std::printf("pty %s: RTS/CTS %s\n", fake.slavePath().c_str(),
              port.value().hardwareFlowControl() ? "kept in termios (no modem lines on a pty)"
                                                 : "refused, opened without it");
}

TEST(RehaStimSerial, PortWritesTimeOutWhenNothingDrainsAndReportsAHangUp) {
  int master = -1;
  int slave = -1;
  char name[128] = {};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  auto opened = SerialPort::open(name);
  ASSERT_TRUE(opened) << opened.error();
  SerialPort port = std::move(opened).value();
  // nobody reads the master side: the line's buffer fills as it would with CTS held off
  const std::vector<uint8_t> block(1 << 20, 0x41);
  const auto t0 = Clock::now();
  const std::string error = port.write(block, 50ms);
  const double waited_ms = ms(Clock::now() - t0);
  EXPECT_EQ(error.rfind(std::string(name) + ": write timed out after 50 ms (", 0), 0u) << error;
  EXPECT_GE(waited_ms, 49.0);
  EXPECT_LT(waited_ms, 50.0 + 500.0);
  std::array<uint8_t, 4> buffer{};
  auto nothing = port.read(buffer, 20ms);
  ASSERT_TRUE(nothing) << nothing.error();
  EXPECT_EQ(nothing.value(), 0u);
  std::printf("write timeout 50 ms on a full line: returned after %.1f ms\n", waited_ms);
  // the other end goes away (a pulled USB cable): reads fail, naming the port
  close(slave);
  close(master);
  auto gone = port.read(buffer, 200ms);
  ASSERT_FALSE(gone);
  EXPECT_EQ(gone.error().rfind(std::string(name) + ": ", 0), 0u) << gone.error();
}

TEST(RehaStimSerial, InitThenUpdatesAreTheExpectedBytesAndRoundTripIsMeasured) {
  FakeRehaStim fake;
  auto opened = RehaStimStimulator::open(configFor(fake));
  ASSERT_TRUE(opened) << opened.error();
  auto& stim = *opened.value();
  EXPECT_EQ(stim.describe(), "RehaStim1 on " + fake.slavePath());

  ASSERT_TRUE(stim.apply(twoChannels())) << stim.deviceFault();
  ASSERT_TRUE(fake.waitFor(2, 1000ms));
  auto got = fake.received();
  ASSERT_EQ(got.size(), 2u);
  // RehaStim channels 1 and 5 (Stim 0x11), Group_Time 3 (t2 3 ms), Main_Time 48 (40 Hz):
  // check = 0 + 17 + 0 + 3 + 48 = 68 mod 8 = 4
  EXPECT_EQ(got[0].frame.bytes, (sm::Bytes{0x90, 0x04, 0x20, 0x00, 0x30, 0x30}));
  // (0, 300, 60) (0, 250, 40: 41 mA rounded down); check = 650 mod 32 = 10
  EXPECT_EQ(got[1].frame.bytes, (sm::Bytes{0xAA, 0x02, 0x2C, 0x3C, 0x01, 0x7A, 0x28}));

  // 300 updates of the same channel list: updates only, each one acknowledged
  std::vector<double> round_trip_ms;
  std::vector<double> apply_ms;
  for (int i = 0; i < 300; ++i) {
    auto c = twoChannels();
    c.channels[0].current_mA = 20.0 + (i % 50);
    const auto t0 = Clock::now();
    ASSERT_TRUE(stim.apply(c)) << stim.deviceFault();
    apply_ms.push_back(ms(Clock::now() - t0));
    round_trip_ms.push_back(stim.lastUpdateRoundTrip_s() * 1000.0);
  }
  ASSERT_TRUE(fake.waitFor(302, 1000ms));
  got = fake.received();
  ASSERT_EQ(got.size(), 302u);
  for (int i = 0; i < 300; ++i) {
    const auto& f = got[static_cast<size_t>(2 + i)].frame;
    ASSERT_EQ(f.kind, sm::CommandKind::update) << i;
    const int current = 2 * ((20 + (i % 50)) / 2);
    const auto expected = sm::encodeUpdate(sm::UpdateFields{{{0, 300, current}, {0, 250, 40}}});
    ASSERT_EQ(f.bytes, expected.value()) << i;
  }
  EXPECT_EQ(stim.updatesSent(), 301);
  std::sort(round_trip_ms.begin(), round_trip_ms.end());
  std::sort(apply_ms.begin(), apply_ms.end());
  std::printf(
      "update round trip over the pty (300 updates): median %.3f ms, p99 %.3f ms, "
      "max %.3f ms; apply() median %.3f ms\n",
      round_trip_ms[150], round_trip_ms[296], round_trip_ms.back(), apply_ms[150]);
  EXPECT_LT(round_trip_ms[150], 25.0);  // generous: the fake answers at once

  // a new frequency and a new channel set each re-initialise; nothing pulsing -> stop
  fake.clear();
  auto c = twoChannels();
  c.frequency_Hz = 30.0;  // Main_Time 65 (29.85 Hz, never faster)
  ASSERT_TRUE(stim.apply(c));
  c.channels[session::channelOf(1, fes::MuscleGroup::gluteus_maximus)] = {80.0,
                                                                          400.0};  // channel 6
  ASSERT_TRUE(stim.apply(c));
  ASSERT_TRUE(stim.apply(session::StimulationCommand{}));
  ASSERT_TRUE(stim.apply(session::StimulationCommand{}));  // already stopped: nothing sent
  ASSERT_TRUE(fake.waitFor(5, 1000ms));
  std::this_thread::sleep_for(20ms);
  got = fake.received();
  ASSERT_EQ(got.size(), 5u);
  const auto init_30Hz = std::get<sm::InitFields>(*got[0].frame.command);
  EXPECT_EQ(init_30Hz, (sm::InitFields{0, 0x11, 0, 3, 65}));
  EXPECT_EQ(got[1].frame.kind, sm::CommandKind::update);
  const auto init_3ch = std::get<sm::InitFields>(*got[2].frame.command);
  EXPECT_EQ(init_3ch, (sm::InitFields{0, 0x31, 0, 3, 65}));
  EXPECT_EQ(std::get<sm::UpdateFields>(*got[3].frame.command),
            (sm::UpdateFields{{{0, 300, 60}, {0, 250, 40}, {0, 400, 80}}}));
  EXPECT_EQ(got[4].frame.bytes, sm::Bytes{0xC0});
  EXPECT_TRUE(fake.violations().empty()) << fake.violations().front();
  EXPECT_EQ(stim.deviceFault(), "");
}

TEST(RehaStimSerial, AllWiredChannelListNeedsNoInitWhenAMuscleSwitches) {
  FakeRehaStim fake;
  auto config = configFor(fake);
  config.channel_list = fes::devices::RehaStimChannelList::all_wired;
  config.channel_map = {1, 2, 0, 5, 6, 0};  // gluteus not wired
  auto stim = RehaStimStimulator::open(config).value();
  auto c = twoChannels();  // right quadriceps (1) and left hamstrings (6)
  ASSERT_TRUE(stim->apply(c));
  c.channels[session::channelOf(0, fes::MuscleGroup::hamstrings)] = {50.0, 200.0};  // on
  c.channels[session::channelOf(1, fes::MuscleGroup::hamstrings)] = {};             // off
  c.channels[session::channelOf(0, fes::MuscleGroup::gluteus_maximus)] = {90.0, 300.0};
  ASSERT_TRUE(stim->apply(c));
  ASSERT_TRUE(fake.waitFor(3, 1000ms));
  std::this_thread::sleep_for(20ms);
  const auto got = fake.received();
  ASSERT_EQ(got.size(), 3u);  // one init for both commands
  // channels 1, 2, 5, 6: two per module, t2 >= 3 ms
  EXPECT_EQ(std::get<sm::InitFields>(*got[0].frame.command), (sm::InitFields{0, 0x33, 0, 3, 48}));
  EXPECT_EQ(std::get<sm::UpdateFields>(*got[1].frame.command),
            (sm::UpdateFields{{{0, 300, 60}, {0, 0, 0}, {0, 0, 0}, {0, 250, 40}}}));
  // the unwired gluteus is never stimulated
  EXPECT_EQ(std::get<sm::UpdateFields>(*got[2].frame.command),
            (sm::UpdateFields{{{0, 300, 60}, {0, 200, 50}, {0, 0, 0}, {0, 0, 0}}}));
  EXPECT_TRUE(fake.violations().empty()) << fake.violations().front();
}

TEST(RehaStimSerial, ErrorAcknowledgementFailsApplyWithTheDevicesFault) {
  FakeRehaStim fake;
  auto stim = RehaStimStimulator::open(configFor(fake)).value();
  ASSERT_TRUE(stim->apply(twoChannels()));
  fake.answer(sm::CommandKind::update, Answer::error);
  EXPECT_FALSE(stim->apply(twoChannels()));
  EXPECT_EQ(stim->deviceFault(), "RehaStim1 on " + fake.slavePath() +
                                     ": error acknowledgement of the update (byte 0x40)");
  // init, update, the refused update, then at once a stop; the fault holds: nothing more
  // is sent until it is cleared
  ASSERT_TRUE(fake.waitFor(4, 1000ms));
  EXPECT_EQ(fake.received()[2].frame.kind, sm::CommandKind::update);
  EXPECT_EQ(fake.received()[3].frame.bytes, sm::Bytes{0xC0});
  EXPECT_FALSE(stim->apply(twoChannels()));
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(fake.count(), 4u);
  // cleared: starts over with an init
  fake.answer(sm::CommandKind::update, Answer::ok);
  stim->clearFault();
  EXPECT_EQ(stim->deviceFault(), "");
  ASSERT_TRUE(stim->apply(twoChannels())) << stim->deviceFault();
  ASSERT_TRUE(fake.waitFor(6, 1000ms));
  EXPECT_EQ(fake.received()[4].frame.kind, sm::CommandKind::init);
  EXPECT_EQ(fake.received()[5].frame.kind, sm::CommandKind::update);
  // an error to the init is the same
  fake.answer(sm::CommandKind::init, Answer::error);
  auto c = twoChannels();
  c.frequency_Hz = 20.0;
  EXPECT_FALSE(stim->apply(c));
  EXPECT_NE(stim->deviceFault().find("error acknowledgement of the init (byte 0x00)"),
            std::string::npos);
}

TEST(RehaStimSerial, NoAcknowledgementTimesOutWithinTheConfiguredTime) {
  FakeRehaStim fake;
  auto config = configFor(fake);
  config.ack_timeout = 30ms;
  auto stim = RehaStimStimulator::open(config).value();
  ASSERT_TRUE(stim->apply(twoChannels()));
  fake.answer(sm::CommandKind::update, Answer::none);
  auto t0 = Clock::now();
  EXPECT_FALSE(stim->apply(twoChannels()));
  const double silent_ms = ms(Clock::now() - t0);
  EXPECT_EQ(stim->deviceFault(),
            "RehaStim1 on " + fake.slavePath() + ": no acknowledgement of the update within 30 ms");
  ASSERT_TRUE(fake.waitFor(4, 1000ms));  // init, update, the unanswered update, a stop
  EXPECT_EQ(fake.received()[3].frame.bytes, sm::Bytes{0xC0});
  // an answer later than the timeout is the same as none
  stim->clearFault();
  fake.answer(sm::CommandKind::update, Answer::late);
  fake.lateBy(80ms);
  t0 = Clock::now();
  EXPECT_FALSE(stim->apply(twoChannels()));
  const double late_ms = ms(Clock::now() - t0);
  // (after clearFault the init goes first and is answered at once; the update late)
  EXPECT_EQ(stim->deviceFault(),
            "RehaStim1 on " + fake.slavePath() + ": no acknowledgement of the update within 30 ms");
  std::printf("ack timeout 30 ms: no answer -> apply false after %.1f ms; late answer -> %.1f ms\n",
              silent_ms, late_ms);
  EXPECT_GE(silent_ms, 29.0);
  EXPECT_LT(silent_ms, 30.0 + 500.0);  // generous: a loaded CI box
  EXPECT_GE(late_ms, 29.0);
  EXPECT_LT(late_ms, 30.0 + 500.0);
}

TEST(RehaStimSerial, StopAllSendsTheStopByteAtOnceFromAnyThread) {
  FakeRehaStim fake;
  auto stim = RehaStimStimulator::open(configFor(fake)).value();
  ASSERT_TRUE(stim->apply(twoChannels()));
  ASSERT_TRUE(fake.waitFor(2, 1000ms));
  Clock::time_point t0;
  double call_ms = 0.0;
  std::thread other([&] {
    t0 = Clock::now();
    stim->stopAll();
    call_ms = ms(Clock::now() - t0);
  });
  other.join();
  ASSERT_TRUE(fake.waitFor(3, 1000ms));
  auto got = fake.received();
  EXPECT_EQ(got[2].frame.bytes, sm::Bytes{0xC0});
  const double delivered_ms = ms(got[2].at - t0);
  EXPECT_FALSE(fake.stimulating());
  // the next command starts over with an init (the stop's acknowledgement is skipped)
  ASSERT_TRUE(stim->apply(twoChannels())) << stim->deviceFault();
  ASSERT_TRUE(fake.waitFor(5, 1000ms));
  got = fake.received();
  EXPECT_EQ(got[3].frame.kind, sm::CommandKind::init);
  EXPECT_EQ(got[4].frame.kind, sm::CommandKind::update);

  // a stop while apply() waits for an acknowledgement that never comes: not blocked by it,
  // and the stop wins (apply returns without a fault, the device stays stopped)
  fake.answer(sm::CommandKind::update, Answer::none);
  std::atomic<bool> applied{false};
  std::thread session_thread([&] { applied = stim->apply(twoChannels()); });
  ASSERT_TRUE(fake.waitFor(6, 1000ms));
  const auto t1 = Clock::now();
  stim->stopAll();
  const double pending_call_ms = ms(Clock::now() - t1);
  session_thread.join();
  ASSERT_TRUE(fake.waitFor(7, 1000ms));
  got = fake.received();
  EXPECT_EQ(got[6].frame.bytes, sm::Bytes{0xC0});
  EXPECT_TRUE(applied.load());
  EXPECT_EQ(stim->deviceFault(), "");
  EXPECT_FALSE(fake.stimulating());
  std::printf(
      "stopAll: call %.3f ms, 0xC0 at the device %.3f ms after the call; during a "
      "pending acknowledgement: call %.3f ms\n",
      call_ms, delivered_ms, pending_call_ms);
  EXPECT_LT(call_ms, 100.0);  // generous; bounded by stop_lock_timeout + stop_write_timeout
  EXPECT_LT(pending_call_ms, 100.0);
}

TEST(RehaStimSerial, RefusedCommandsStopAndSendNoPulse) {
  FakeRehaStim fake;
  auto stim = RehaStimStimulator::open(configFor(fake)).value();
  auto c = twoChannels();
  c.channels[2].current_mA = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(stim->apply(c));
  EXPECT_EQ(stim->deviceFault().substr(stim->deviceFault().find(": ") + 2),
            "command refused: channel 2 current nan mA, width 0.000000 us (need finite, >= 0)");
  stim->clearFault();
  c = twoChannels();
  c.frequency_Hz = 500.0;
  EXPECT_FALSE(stim->apply(c));
  EXPECT_NE(stim->deviceFault().find("frequency = 500.000000 Hz is outside"), std::string::npos);
  std::this_thread::sleep_for(20ms);
  const auto got = fake.received();
  ASSERT_EQ(got.size(), 2u);  // one stop per refusal, nothing else
  for (const auto& r : got) EXPECT_EQ(r.frame.bytes, sm::Bytes{0xC0});
}

TEST(RehaStimSerial, ClosingTheDriverWhileStimulatingStopsTheDevice) {
  FakeRehaStim fake;
  {
    auto stim = RehaStimStimulator::open(configFor(fake)).value();
    ASSERT_TRUE(stim->apply(twoChannels()));
  }
  ASSERT_TRUE(fake.waitFor(3, 1000ms));
  EXPECT_EQ(fake.received()[2].frame.bytes, sm::Bytes{0xC0});
}

}  // namespace
