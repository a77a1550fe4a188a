// Two processes on the loopback device bus: the real fescycle-stim-bridge binary (a child
// of the test, its own DDS domain per test) on the slave side of a pseudo-terminal, the
// pty fake RehaStim1 (tests/devices/fake_rehastim.h) on the master side, and the controller
// in the test process (DdsStimulator, a raw session control writer). Checks the ScienceMode1
// bytes that commands become, that the bridge stops stimulation by itself when the
// controller falls silent, on an emergency stop, on a command over its limits, on the
// device's error acknowledgement (reported in the status) and on SIGTERM, and that bad
// options exit 2 with one line. Latencies are measured at the fake and printed; asserted
// only with wide margins (a loaded 2-core CI machine).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "../support/child_process.h"
#include "../support/dds_domains.h"
#include "../support/dds_loopback.h"
#include "dds/bus_messages.h"
#include "dds/dds_bus.h"
#include "dds/dds_stimulator.h"
#include "fake_rehastim.h"

namespace {

namespace sm = fes::devices::sciencemode1;
namespace msg = fescycle::msg;
using namespace fes;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
// the fake, the child process, the domain table and the loopback bus (tests/support)
using namespace fes::testing;

int domainFor(int test_index) { return ddsDomainFor(kStimBridgeDomains, test_index); }

std::vector<std::string> bridgeArgs(const std::string& port, int domain,
                                    const std::vector<std::string>& extra = {}) {
  // the fake answers from the test process: on a loaded CI box later than a device would
  std::vector<std::string> args = {FES_STIM_BRIDGE_BIN,    "--port",           port, "--domain",
                                   std::to_string(domain), "--ack-timeout-ms", "300"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// right quadriceps 41 mA 300 us, left quadriceps 41 mA 250 us, 40 Hz: inside the bridge's
// default limits (60 mA, 300 us, 20-50 Hz); the device takes 40 mA (its 2 mA step)
session::StimulationCommand quadricepsCommand(double current_mA = 41.0) {
  session::StimulationCommand c;
  c.channels[session::channelOf(0, MuscleGroup::quadriceps)] = {current_mA, 300.0};
  c.channels[session::channelOf(1, MuscleGroup::quadriceps)] = {current_mA, 250.0};
  c.frequency_Hz = 40.0;
  return c;
}

// the first stop byte the fake received at or after `from`
std::optional<Clock::time_point> stopByteAfter(const FakeRehaStim& fake, Clock::time_point from) {
  for (const auto& r : fake.received()) {
    if (r.at >= from && r.frame.bytes == sm::Bytes{sm::kStopByte}) return r.at;
  }
  return std::nullopt;
}

// updates on the line after the first stop byte at or after `from` (in the order the
// device read them: an update already on its way when the stop came is before it)
size_t updatesAfterTheStop(const FakeRehaStim& fake, Clock::time_point from) {
  const auto got = fake.received();
  size_t i = 0;
  while (i < got.size() && !(got[i].at >= from && got[i].frame.bytes == sm::Bytes{sm::kStopByte}))
    ++i;
  size_t n = 0;
  for (; i < got.size(); ++i)
    if (got[i].frame.kind == sm::CommandKind::update) ++n;
  return n;
}

// The controller side: a DdsStimulator (commands, the bridge's status) and a raw session
// control writer (the operator's buttons), on the test's domain.
struct Controller {
  std::unique_ptr<devices::DdsBus> bus;
  std::unique_ptr<devices::DdsStimulator> stimulator;
  eprosima::fastdds::dds::DataWriter* control = nullptr;
  std::uint32_t control_number = 0;

  explicit Controller(int domain) {
    auto b = devices::DdsBus::create(loopbackDdsOptions(domain));
    EXPECT_TRUE(b) << b.error();
    if (!b) return;
    bus = std::move(b).value();
    auto s = devices::DdsStimulator::create(*bus);
    EXPECT_TRUE(s) << s.error();
    if (s) stimulator = std::move(s).value();
    control = bus->createWriter(devices::BusTopic::session_control);
    EXPECT_NE(control, nullptr);
  }
  ~Controller() {
    stimulator.reset();  // before the bus
    bus.reset();
  }
  // the bridge joined: it reads our commands and its status arrives
  bool bridgeFound() {
    return stimulator && waitFor(
                             [&] {
                               return stimulator->matchedCommandReaders() > 0 &&
                                      stimulator->latestStatus().has_value();
                             },
                             milliseconds{8000});
  }
  bool send(std::uint8_t kind) {
    msg::SessionControl c;
    c.kind(kind);
    c.control_number(++control_number);
    return control->write(&c);
  }
  std::optional<msg::StimulatorStatus> status() const { return stimulator->latestStatus(); }
  bool bridgeStimulates() const {
    const auto s = status();
    return s && devices::stimulates(devices::appliedOf(*s));
  }
  // commands every 25 ms, as the session loop sends them, until `done`; the last send time
  template <typename Done>
  Clock::time_point stimulateUntil(Done&& done, milliseconds timeout,
                                   const session::StimulationCommand& command) {
    Clock::time_point last{};
    const auto deadline = Clock::now() + timeout;
    auto next = Clock::now();
    while (Clock::now() < deadline && !done()) {
      stimulator->apply(command);
      last = Clock::now();
      next += milliseconds{25};
      std::this_thread::sleep_until(next);
    }
    return last;
  }
};

// A bystander on the bus that only reads the bridge's status (no command writer of its own:
// it must not keep a controller alive).
class StatusWatcher final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit StatusWatcher(int domain) {
    auto b = devices::DdsBus::create(loopbackDdsOptions(domain));
    EXPECT_TRUE(b) << b.error();
    if (!b) return;
    bus_ = std::move(b).value();
    reader_ = bus_->createReader(devices::BusTopic::stimulator_status, this);
    EXPECT_NE(reader_, nullptr);
  }
  ~StatusWatcher() override { bus_.reset(); }  // the reader (and this listener's use) first
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    msg::StimulatorStatus status;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&status, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::lock_guard lock(mutex_);
      latest_ = status;
    }
  }
  std::optional<msg::StimulatorStatus> latest() const {
    const std::lock_guard lock(mutex_);
    return latest_;
  }

 private:
  mutable std::mutex mutex_;
  std::optional<msg::StimulatorStatus> latest_;
  std::unique_ptr<devices::DdsBus> bus_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

class StimBridgeProcess : public ::testing::Test {
 protected:
  void SetUp() override { shm_before_ = fastDdsShmEntries(); }
  void TearDown() override {
    const auto left = addedShmEntries(shm_before_, fastDdsShmEntries());
    EXPECT_TRUE(left.empty()) << "left in /dev/shm: " << left.front();
    EXPECT_TRUE(fake_.violations().empty()) << fake_.violations().front();
  }
  // starts the bridge on the fake's port and the controller; true when they found each other
  bool start(int test_index, const std::vector<std::string>& extra = {}) {
    const int domain = domainFor(test_index);
    bridge_.emplace(bridgeArgs(fake_.slavePath(), domain, extra), ChildOutput::stderr_to_pipe);
    controller_.emplace(domain);
    return controller_->bridgeFound();
  }
  // stimulation running: the bridge reports what it applies
  bool stimulating(milliseconds timeout = milliseconds{3000}) {
    const auto command = quadricepsCommand();
    controller_->stimulateUntil([&] { return controller_->bridgeStimulates(); }, timeout, command);
    return controller_->bridgeStimulates();
  }

  FakeRehaStim fake_;
  std::optional<ChildProcess> bridge_;
  std::optional<Controller> controller_;
  std::set<std::string> shm_before_;
};

TEST_F(StimBridgeProcess, CommandsReachTheDeviceAsScienceMode1UpdatesAndTheStatusSaysSo) {
  ASSERT_TRUE(start(0));
  const auto t0 = Clock::now();
  ASSERT_TRUE(stimulating());
  // 300 ms of 25 ms commands: the device sees one init, then an update each ~25 ms
  controller_->stimulateUntil([] { return false; }, milliseconds{300}, quadricepsCommand());
  const auto got = fake_.received();
  ASSERT_GE(got.size(), 2u);
  // channels 0 and 3 (right and left quadriceps) -> RehaStim channels 1 and 4; 40 Hz -> t1
  // = 25 ms (Main_Time 48); 41 mA rounded down to the 2 mA step
  EXPECT_EQ(got[0].frame.kind, sm::CommandKind::init);
  const auto init = std::get<sm::InitFields>(*got[0].frame.command);
  EXPECT_EQ(init.channel_stim, 0b1001);
  EXPECT_EQ(init.main_time, 48);
  const auto expected = sm::encodeUpdate(sm::UpdateFields{{{0, 300, 40}, {0, 250, 40}}});
  ASSERT_TRUE(expected) << expected.error();
  size_t updates = 0;
  for (size_t i = 1; i < got.size(); ++i) {
    ASSERT_EQ(got[i].frame.bytes, expected.value()) << "packet " << i;
    ++updates;
  }
  const double seconds = msBetween(got[1].at, got.back().at) / 1000.0;
  std::printf(
      "[ measured ] %zu updates in %.2f s at the device (%.1f Hz; 40 Hz expected), "
      "first command -> init %.1f ms\n",
      updates, seconds, static_cast<double>(updates - 1) / seconds, msBetween(t0, got[0].at));
  EXPECT_GE(updates, 8u);
  // the status of the newest command (it may be on its way)
  const std::uint64_t sent = controller_->stimulator->commandsSent();
  EXPECT_TRUE(waitFor(
      [&] {
        const auto s = controller_->status();
        return s && s->acknowledged_command() == sent;
      },
      milliseconds{1000}));
  const auto status = controller_->status();
  ASSERT_TRUE(status);
  const auto applied = devices::appliedOf(*status);
  EXPECT_DOUBLE_EQ(applied.channels[0].current_mA, 40.0);  // what the device puts out
  EXPECT_DOUBLE_EQ(applied.channels[0].pulse_width_us, 300.0);
  EXPECT_DOUBLE_EQ(applied.channels[3].pulse_width_us, 250.0);
  EXPECT_DOUBLE_EQ(applied.frequency_Hz, 40.0);
  EXPECT_EQ(status->stop_reason(), "");
  EXPECT_FALSE(status->connection_fault());
  EXPECT_EQ(status->acknowledged_command(), sent);
}

TEST_F(StimBridgeProcess, ASilentControllerIsStoppedByTheBridgeItself) {
  ASSERT_TRUE(start(1));
  ASSERT_TRUE(stimulating());
  // 200 ms of a healthy controller, then it freezes (the process is alive, the bus too)
  const auto last =
      controller_->stimulateUntil([] { return false; }, milliseconds{200}, quadricepsCommand());
  const auto deadline = last + milliseconds{100};  // the bridge's --lapse-ms default
  ASSERT_TRUE(waitFor([&] { return stopByteAfter(fake_, last).has_value(); }, milliseconds{2000}));
  const auto stop_at = *stopByteAfter(fake_, last);
  const double after_deadline_ms = msBetween(deadline, stop_at);
  ASSERT_TRUE(waitFor([&] { return !controller_->bridgeStimulates(); }, milliseconds{1000}));
  const auto status = controller_->status();
  std::printf(
      "[ measured ] controller silent -> 0xC0 at the device %.1f ms after the 100 ms lapse "
      "deadline (%.1f ms after the last command); reason '%s'\n",
      after_deadline_ms, msBetween(last, stop_at), status->stop_reason().c_str());
  EXPECT_GE(after_deadline_ms, -5.0) << "not before the controller was late";
  EXPECT_LT(after_deadline_ms, 400.0);  // goal a few ms; generous for a loaded box
  EXPECT_EQ(status->stop_reason().rfind("controller lapse: ", 0), 0u) << status->stop_reason();
  EXPECT_EQ(updatesAfterTheStop(fake_, last), 0u);
}

TEST_F(StimBridgeProcess, AControllerThatLeavesTheBusIsStoppedBeforeItsCommandsLapse) {
  ASSERT_TRUE(start(6, {"--lapse-ms", "1000"}));  // so that only the liveliness can stop it
  StatusWatcher watcher(domainFor(6));
  ASSERT_TRUE(stimulating());
  ASSERT_TRUE(waitFor([&] { return watcher.latest().has_value(); }, milliseconds{3000}));
  controller_->stimulateUntil([] { return false; }, milliseconds{100}, quadricepsCommand());
  const auto gone = Clock::now();
  controller_.reset();  // its writer leaves the bus (a controller process that exited)
  ASSERT_TRUE(waitFor([&] { return stopByteAfter(fake_, gone).has_value(); }, milliseconds{3000}));
  const auto stop_at = *stopByteAfter(fake_, gone);
  ASSERT_TRUE(
      waitFor([&] { return !watcher.latest()->stop_reason().empty(); }, milliseconds{1000}));
  std::printf("[ measured ] controller left the bus -> 0xC0 at the device %.1f ms; reason '%s'\n",
              msBetween(gone, stop_at), watcher.latest()->stop_reason().c_str());
  EXPECT_EQ(watcher.latest()->stop_reason(), "controller lost");
  EXPECT_LT(msBetween(gone, stop_at), 900.0) << "before the 1000 ms lapse";
}

TEST_F(StimBridgeProcess, AnEmergencyStopStopsAtOnceAndLatchesUntilAStart) {
  ASSERT_TRUE(start(2));
  ASSERT_TRUE(stimulating());
  std::atomic<bool> done{false};
  std::thread session([&] {  // the session loop sends all along; it does not know
    controller_->stimulateUntil([&] { return done.load(); }, milliseconds{4000},
                                quadricepsCommand());
  });
  std::this_thread::sleep_for(milliseconds{100});
  const auto pressed = Clock::now();
  ASSERT_TRUE(controller_->send(msg::SESSION_EMERGENCY_STOP));
  const bool stopped =
      waitFor([&] { return stopByteAfter(fake_, pressed).has_value(); }, milliseconds{2000}, {});
  const auto stop_at = stopByteAfter(fake_, pressed);
  const bool reported = waitFor(
      [&] {
        const auto s = controller_->status();
        return s && s->stop_reason() == "emergency stop" && !controller_->bridgeStimulates();
      },
      milliseconds{2000});
  const double reported_ms = msBetween(pressed, Clock::now());
  // still commands for 300 ms: refused while latched, nothing more at the device
  std::this_thread::sleep_for(milliseconds{300});
  const size_t updates_latched = updatesAfterTheStop(fake_, pressed);
  EXPECT_EQ(controller_->status()->acknowledged_control(), controller_->control_number);
  // a start re-admits: updates again
  ASSERT_TRUE(controller_->send(msg::SESSION_START));
  const bool again = waitFor([&] { return controller_->bridgeStimulates(); }, milliseconds{2000});
  done = true;
  session.join();
  ASSERT_TRUE(stopped && stop_at);
  std::printf(
      "[ measured ] e-stop on the bus -> 0xC0 at the device %.2f ms (goal <= 50 ms); "
      "status 'emergency stop' at the controller %.1f ms\n",
      msBetween(pressed, *stop_at), reported_ms);
  EXPECT_LT(msBetween(pressed, *stop_at), 500.0);  // goal 50 ms; generous for a loaded box
  EXPECT_TRUE(reported) << "status: '" << controller_->status()->stop_reason() << "', applied "
                        << devices::appliedOf(*controller_->status()).channels[0].current_mA
                        << " mA";
  EXPECT_EQ(updates_latched, 0u) << "a command while latched is refused";
  EXPECT_TRUE(again) << "a start re-admits the controller";
}

TEST_F(StimBridgeProcess, ACommandOverTheBridgesLimitsIsRefusedAndStops) {
  ASSERT_TRUE(start(3, {"--max-current-mA", "50"}));
  ASSERT_TRUE(stimulating());
  const auto sent = Clock::now();
  controller_->stimulator->apply(quadricepsCommand(52.0));  // 2 mA over the limit
  ASSERT_TRUE(waitFor([&] { return stopByteAfter(fake_, sent).has_value(); }, milliseconds{2000}));
  ASSERT_TRUE(waitFor(
      [&] {
        const auto s = controller_->status();
        return s && !s->stop_reason().empty();
      },
      milliseconds{2000}));
  const auto status = controller_->status();
  std::printf("[ measured ] over-limit command -> 0xC0 at the device %.1f ms; reason '%s'\n",
              msBetween(sent, *stopByteAfter(fake_, sent)), status->stop_reason().c_str());
  EXPECT_EQ(status->stop_reason(),
            "command refused: channel 0 current = 52.000000 mA is outside [0, 50.000000] mA");
  EXPECT_FALSE(controller_->bridgeStimulates());
  for (const auto& r : fake_.received()) {
    if (const auto* u =
            r.frame.command ? std::get_if<sm::UpdateFields>(&*r.frame.command) : nullptr) {
      for (const auto& c : u->channels) EXPECT_LE(c.current_mA, 50);
    }
  }
  // and a controller that keeps sending within the limits stays stopped (latched)
  controller_->stimulateUntil([] { return false; }, milliseconds{150}, quadricepsCommand());
  EXPECT_EQ(updatesAfterTheStop(fake_, sent), 0u);
}

TEST_F(StimBridgeProcess, TheDevicesErrorAcknowledgementIsAFaultInTheStatusClearedByAStart) {
  ASSERT_TRUE(start(4));
  ASSERT_TRUE(stimulating());
  fake_.answer(sm::CommandKind::update, Answer::error);
  const auto failed = Clock::now();
  ASSERT_TRUE(waitFor(
      [&] {
        controller_->stimulator->apply(quadricepsCommand());
        const auto s = controller_->status();
        return s && s->connection_fault();
      },
      milliseconds{2000}, milliseconds{25}));
  const auto status = controller_->status();
  std::printf("[ measured ] error acknowledgement -> fault in the status %.1f ms; reason '%s'\n",
              msBetween(failed, Clock::now()), status->stop_reason().c_str());
  EXPECT_EQ(status->stop_reason(), "device fault: RehaStim1 on " + fake_.slavePath() +
                                       ": error acknowledgement of the update (byte 0x40)");
  EXPECT_FALSE(controller_->bridgeStimulates());
  ASSERT_TRUE(stopByteAfter(fake_, failed));
  // the device is fine again; a start clears the bridge's stop and the device's fault
  fake_.answer(sm::CommandKind::update, Answer::ok);
  ASSERT_TRUE(controller_->send(msg::SESSION_START));
  ASSERT_TRUE(stimulating(milliseconds{2000})) << controller_->status()->stop_reason();
  EXPECT_EQ(controller_->status()->stop_reason(), "");
  EXPECT_FALSE(controller_->status()->connection_fault());
}

TEST_F(StimBridgeProcess, SigtermStopsStimulationFirstThenExitsZero) {
  ASSERT_TRUE(start(5));
  ASSERT_TRUE(stimulating());
  std::atomic<bool> done{false};
  std::thread session([&] {
    controller_->stimulateUntil([&] { return done.load(); }, milliseconds{4000},
                                quadricepsCommand());
  });
  std::this_thread::sleep_for(milliseconds{100});
  const auto signalled = Clock::now();
  const int code = bridge_->stop();
  const auto exited = Clock::now();
  done = true;
  session.join();
  const auto stop_at = stopByteAfter(fake_, signalled);
  ASSERT_TRUE(stop_at) << "no stop byte after SIGTERM";
  std::printf("[ measured ] SIGTERM -> 0xC0 at the device %.1f ms, exit after %.1f ms\n",
              msBetween(signalled, *stop_at), msBetween(signalled, exited));
  EXPECT_EQ(code, 0);
  EXPECT_LT(*stop_at, exited);
  EXPECT_EQ(updatesAfterTheStop(fake_, signalled), 0u);
  EXPECT_FALSE(fake_.stimulating());
}

TEST(StimBridgeOptions, BadOptionsExit2WithOneLineNamingTheOption) {
  FakeRehaStim fake;
  struct Case {
    std::vector<std::string> args;
    std::string names;
  };
  const std::vector<Case> cases = {
      {{}, "--port DEVICE is required"},
      {{"--port", fake.slavePath(), "--max-current-mA", "130"}, "--max-current-mA = '130'"},
      {{"--port", fake.slavePath(), "--max-pulse-width-us", "0"}, "--max-pulse-width-us = '0'"},
      {{"--port", fake.slavePath(), "--max-frequency-Hz", "120"}, "--max-frequency-Hz = '120'"},
      {{"--port", fake.slavePath(), "--min-frequency-Hz", "60"}, "--min-frequency-Hz must not"},
      {{"--port", fake.slavePath(), "--lapse-ms", "10"}, "--lapse-ms = '10'"},
      {{"--port", fake.slavePath(), "--ack-timeout-ms", "2.5"}, "--ack-timeout-ms = '2.5'"},
      {{"--port", fake.slavePath(), "--domain", "400"}, "--domain = '400'"},
      {{"--port", fake.slavePath(), "--dds-profile", "/nonexistent.xml"}, "--dds-profile"},
      {{"--port", "/nonexistent/ttyUSB9"}, "--port: "},
      {{"--port", fake.slavePath(), "--frobnicate", "1"}, "unknown option --frobnicate"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = {FES_STIM_BRIDGE_BIN};
    args.insert(args.end(), c.args.begin(), c.args.end());
    ChildProcess child(args, ChildOutput::stderr_to_pipe);
    const auto code = child.waitExit(milliseconds{5000});
    ASSERT_TRUE(code) << c.names;
    const std::string text = child.stderrText();
    EXPECT_EQ(*code, 2) << c.names << ": " << text;
    EXPECT_EQ(text.rfind("fescycle-stim-bridge: ", 0), 0u) << text;
    EXPECT_NE(text.find(c.names), std::string::npos) << text;
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  }
  EXPECT_TRUE(fake.received().empty()) << "nothing sent to the device on bad options";
}

}  // namespace
