// Two processes on the loopback device bus: the real fescycle-bike-sim binary (a child of
// the test, its own DDS domain per test) and the controller side in the test process
// (DdsRig / DdsStimulator / DdsCrankSensor). Checks that crank samples arrive at >= 100 Hz,
// that a stalled crank stream stops stimulation through the controller's safety layer,
// that a frozen controller is stopped by the bike itself, that an emergency stop on the
// bus turns stimulation off, and that the bike listens on 127.0.0.1 only and leaves nothing
// in /dev/shm. Latencies are measured and printed; asserted only with wide margins (a
// loaded 2-core CI machine).
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/child_process.h"
#include "../support/dds_domains.h"
#include "../support/dds_loopback.h"
#include "../support/real_time_permitted.h"
#include "dds/bus_messages.h"
#include "dds/dds_bus.h"
#include "dds/dds_crank_sensor.h"
#include "dds/dds_rig.h"
#include "dds/dds_stimulator.h"
#include "safety/real_time_thread.h"
#include "safety/safety_limits.h"

namespace {

namespace fs = std::filesystem;
using namespace fes;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
// tests/support: the child process, the domain table, the loopback bus
using namespace fes::testing;

int domainFor(int test_index) { return ddsDomainFor(kBikeSimDomains, test_index); }

// The bike simulator's command line on `domain` (run as a ChildProcess);
// --duration 30 a backstop should the test hang.
std::vector<std::string> bikeSimArgs(int domain, const std::vector<std::string>& extra) {
  std::vector<std::string> args = {FES_BIKE_SIM_BIN, "--domain", std::to_string(domain),
                                   "--duration", "30"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// Local UDP addresses of the process's sockets (/proc: its fds' inodes in /proc/net/udp[6]).
std::vector<std::string> udpAddressesOf(pid_t pid) {
  std::set<std::string> inodes;
  for (const auto& e : fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd")) {
    std::error_code ec;
    const std::string target = fs::read_symlink(e.path(), ec).string();
    if (!ec && target.rfind("socket:[", 0) == 0) inodes.insert(target.substr(8, target.size() - 9));
  }
  std::vector<std::string> addresses;
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string slot, local, remote, state, queues, timer, retr, uid, timeout, inode;
      fields >> slot >> local >> remote >> state >> queues >> timer >> retr >> uid >> timeout >>
          inode;
      if (!inodes.count(inode)) continue;
      const auto colon = local.find(':');
      std::string ip = local.substr(0, colon);
      if (ip.size() == 8) {  // IPv4, little-endian hex
        const unsigned long v = std::stoul(ip, nullptr, 16);
        ip = std::to_string(v & 0xff) + "." + std::to_string((v >> 8) & 0xff) + "." +
             std::to_string((v >> 16) & 0xff) + "." + std::to_string((v >> 24) & 0xff);
      }
      addresses.push_back(ip + ":" +
                          std::to_string(std::stoul(local.substr(colon + 1), nullptr, 16)));
    }
  }
  return addresses;
}

session::StimulationSettings testSettings() {
  session::StimulationSettings s;
  s.max_current_mA = {60, 60, 60, 60, 60, 60};
  s.pulse_width_us = 300.0;
  s.frequency_Hz = 40.0;
  return s;
}

// quadriceps of both legs at 40 mA, 300 us, 40 Hz: stimulating, inside the test limits
session::StimulationCommand stimulatingCommand() {
  session::StimulationCommand c;
  c.channels[session::channelOf(0, MuscleGroup::quadriceps)] = {40.0, 300.0};
  c.channels[session::channelOf(1, MuscleGroup::quadriceps)] = {40.0, 300.0};
  c.frequency_Hz = 40.0;
  return c;
}

std::unique_ptr<devices::DdsRig> makeRig(int domain) {
  auto limits = devices::limitsFromSettings(testSettings(), "test settings");
  EXPECT_TRUE(limits) << limits.error();
  auto rig =
      devices::DdsRig::create(loopbackDdsOptions(domain), limits.value(), milliseconds{8000});
  EXPECT_TRUE(rig) << rig.error();
  return rig ? std::move(rig).value() : nullptr;
}

bool bikeStimulates(devices::DdsStimulator& stimulator) {
  const auto status = stimulator.latestStatus();
  return status && devices::stimulates(devices::appliedOf(*status));
}

// until `done` or the timeout; true when done
// Sends the command every 25 ms through the session's port (the safety layer) until
// `stop` is true or the layer refuses; returns when it stopped sending.
template <typename Stop>
Clock::time_point stimulateUntil(devices::DdsRig& rig, Stop&& stop, milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  auto next = Clock::now();
  while (Clock::now() < deadline && !stop()) {
    if (!rig.ports().stimulator->send(stimulatingCommand())) break;
    next += milliseconds{25};
    std::this_thread::sleep_until(next);
  }
  return Clock::now();
}

// Threads of process `pid` by scheduling policy: {SCHED_FIFO, all}.
std::pair<int, int> fifoThreadsOf(int pid) {
  int fifo = 0, all = 0;
  for (const auto& task :
       std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    ++all;
    if (sched_getscheduler(std::stoi(task.path().filename().string())) == SCHED_FIFO) ++fifo;
  }
  return {fifo, all};
}

class DdsBikeSim : public ::testing::Test {
 protected:
  void SetUp() override { shm_before_ = fastDdsShmEntries(); }
  void TearDown() override {
    const auto left = addedShmEntries(shm_before_, fastDdsShmEntries());
    EXPECT_TRUE(left.empty()) << "left in /dev/shm: " << left.front();
  }
  std::set<std::string> shm_before_;
};

TEST_F(DdsBikeSim, CrankSamplesArriveAtLeast100HzAndTheBikeListensOnLoopbackOnly) {
  const int domain = domainFor(0);
  ChildProcess bike(bikeSimArgs(domain, {}));
  auto rig = makeRig(domain);
  ASSERT_NE(rig, nullptr);
  rig->prepareSession(90.0);
  const auto first = rig->sensor().stats();
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(milliseconds{1000});
  const auto last = rig->sensor().stats();
  const double seconds = msBetween(t0, Clock::now()) / 1000.0;
  const double rate_Hz = static_cast<double>(last.received - first.received) / seconds;
  const double sequence_rate_Hz =
      static_cast<double>(last.newest_sequence - first.newest_sequence) / seconds;
  std::printf("[ measured ] crank samples received %.1f Hz (bike sent %.1f Hz), discarded %llu\n",
              rate_Hz, sequence_rate_Hz, static_cast<unsigned long long>(last.discarded));
  EXPECT_GE(rate_Hz, 100.0);
  EXPECT_EQ(last.discarded, 0u) << "no duplicates or reordering without fault injection";
  // the parked crank: at rest at the prepared angle (sensor noise and quantisation aside)
  const auto reading = rig->sensor().latest();
  ASSERT_TRUE(reading);
  EXPECT_NEAR(reading->crank_angle_deg, 90.0, 2.0);
  EXPECT_NEAR(reading->cadence_rpm, 0.0, 2.0);
  EXPECT_EQ(rig->discovery().peer_role, "bike-sim");
  // the bus's threads (Fast DDS receive / event / discovery) and the bike's crank loop run
  // SCHED_FIFO where permitted, so a busy machine does not hold the stream back
  const auto [mine_fifo, mine_all] = fifoThreadsOf(::getpid());
  const auto [bike_fifo, bike_all] = fifoThreadsOf(bike.pid());
  std::printf("[ measured ] SCHED_FIFO threads: controller %d of %d, bike-sim %d of %d\n",
              mine_fifo, mine_all, bike_fifo, bike_all);
  if (fes::testing::realTimePermitted()) {
    EXPECT_GE(mine_fifo, 2) << "the bus's receive and event threads";
    EXPECT_GE(bike_fifo, 3) << "the bus's threads and the crank loop";
  }

  const std::vector<std::string> addresses = udpAddressesOf(bike.pid());
  std::string all;
  for (const auto& a : addresses) all += a + " ";
  std::printf("[ measured ] bike-sim UDP sockets: %s\n", all.c_str());
  EXPECT_FALSE(addresses.empty());
  for (const auto& a : addresses) EXPECT_EQ(a.rfind("127.0.0.1:", 0), 0u) << a;
  rig.reset();
  EXPECT_EQ(bike.stop(), 0);
}

// A controller starved by a loaded machine can see its stream go stale before the bike's
// freeze at 1.0 s: a real stop, but not the one this test measures. Such an attempt (the
// newest sample older than 0.9 s) is ridden again, up to three times in all; every attempt
// must still stop on stale crank data.
TEST_F(DdsBikeSim, AStalledCrankStreamStopsStimulationThroughTheSafetyLayer) {
  constexpr int kAttempts = 3;
  for (int attempt = 1; attempt <= kAttempts; ++attempt) {
    const int domain = domainFor(1);
    ChildProcess bike(bikeSimArgs(domain, {"--freeze-at", "1.0"}));
    auto rig = makeRig(domain);
    ASSERT_NE(rig, nullptr);
    rig->prepareSession(0.0);
    // stimulate; track the arrival of the newest sample (on the controller's clock)
    double last_arrival_s = 0.0;
    bool bike_stimulated = false;
    stimulateUntil(
        *rig,
        [&] {
          if (const auto r = rig->sensor().latest()) last_arrival_s = r->time_s;
          bike_stimulated = bike_stimulated || bikeStimulates(rig->stimulator());
          return false;
        },
        milliseconds{4000});
    const double latched_s = rig->clock().now_s();
    ASSERT_EQ(rig->safety().fault(), session::StopCause::stale_crank_data)
        << rig->safety().stopReason();
    EXPECT_TRUE(bike_stimulated) << "the bike applied the commands before the stall";
    ASSERT_TRUE(waitFor([&] { return !bikeStimulates(rig->stimulator()); }, milliseconds{1000}));
    const double off_s = rig->clock().now_s();
    const double stall_ms = (latched_s - last_arrival_s) * 1000.0;
    const double off_ms = (off_s - last_arrival_s) * 1000.0;
    std::printf(
        "[ measured ] attempt %d: crank stall -> safety layer stopped %.1f ms (goal <= 125 ms: "
        "the 100-ms stale timeout + one 25-ms update), bike status off %.1f ms, newest sample "
        "at %.3f s\n",
        attempt, stall_ms, off_ms, last_arrival_s);
    EXPECT_LT(stall_ms, 500.0);
    EXPECT_LT(off_ms, 1000.0);
    if (last_arrival_s > 0.9) return;  // the freeze, not a starved moment, stopped it
  }
  ADD_FAILURE() << "every attempt went stale before the bike's freeze at 1.0 s";
}

TEST_F(DdsBikeSim, AFrozenControllerIsStoppedByTheBikeItself) {
  const int domain = domainFor(2);
  ChildProcess bike(bikeSimArgs(domain, {}));
  // the controller as a raw command stream, with no safety layer or watchdog of its own
  // on this side (a whole controller process frozen): only the bike can stop it
  auto bus = devices::DdsBus::create(loopbackDdsOptions(domain));
  ASSERT_TRUE(bus) << bus.error();
  auto stimulator = devices::DdsStimulator::create(*bus.value());
  ASSERT_TRUE(stimulator) << stimulator.error();
  devices::DdsStimulator& s = *stimulator.value();
  ASSERT_TRUE(waitFor([&] { return s.matchedCommandReaders() > 0 && s.latestStatus(); },
                      milliseconds{8000}));
  Clock::time_point last_command;
  const auto until = Clock::now() + milliseconds{3000};
  while (Clock::now() < until && !bikeStimulates(s)) {
    ASSERT_TRUE(s.apply(stimulatingCommand()));
    last_command = Clock::now();
    std::this_thread::sleep_for(milliseconds{25});
  }
  ASSERT_TRUE(bikeStimulates(s)) << "the bike applies the commands";
  // frozen: no more commands
  ASSERT_TRUE(waitFor([&] { return !bikeStimulates(s); }, milliseconds{2000}));
  const double off_ms = msBetween(last_command, Clock::now());
  waitFor([&] { return !s.latestStatus()->stop_reason().empty(); }, milliseconds{500});
  const auto status = s.latestStatus();
  std::printf(
      "[ measured ] controller frozen -> bike stopped %.1f ms after the last command "
      "(its lapse timeout 100 ms), reason '%s'\n",
      off_ms, status->stop_reason().c_str());
  EXPECT_EQ(status->stop_reason(), "controller commands lapsed");
  EXPECT_GE(off_ms, 90.0) << "not before the lapse timeout";
  EXPECT_LT(off_ms, 1000.0);
  // a command after the lapse is not applied: the stop holds until a session start
  ASSERT_TRUE(s.apply(stimulatingCommand()));
  std::this_thread::sleep_for(milliseconds{150});
  EXPECT_FALSE(bikeStimulates(s));
}

TEST_F(DdsBikeSim, AnEmergencyStopOnTheBusTurnsStimulationOff) {
  const int domain = domainFor(3);
  ChildProcess bike(bikeSimArgs(domain, {}));
  auto rig = makeRig(domain);
  ASSERT_NE(rig, nullptr);
  // the operator's e-stop button: another participant on the bus
  auto button_bus = devices::DdsBus::create(loopbackDdsOptions(domain));
  ASSERT_TRUE(button_bus) << button_bus.error();
  auto* button = button_bus.value()->createWriter(devices::BusTopic::session_control);
  ASSERT_NE(button, nullptr);
  rig->prepareSession(0.0);
  fescycle::msg::SessionControl stop;
  stop.kind(fescycle::msg::SESSION_EMERGENCY_STOP);
  stop.control_number(1);
  // the session loop sends all along (it does not know of the button)
  std::atomic<bool> done{false};
  std::thread controller([&] {
    stimulateUntil(
        *rig, [&] { return done.load(); }, milliseconds{5000});
  });
  const bool stimulated =
      waitFor([&] { return bikeStimulates(rig->stimulator()); }, milliseconds{3000});
  std::this_thread::sleep_for(milliseconds{300});
  const bool still = bikeStimulates(rig->stimulator()) && !rig->safety().latched();
  const auto pressed = Clock::now();
  ASSERT_TRUE(button->write(&stop));
  const bool off = waitFor(
      [&] {
        const auto s = rig->stimulator().latestStatus();
        return s && !devices::stimulates(devices::appliedOf(*s)) &&
               s->stop_reason() == "emergency stop";
      },
      milliseconds{2000}, milliseconds{0});
  const double off_ms = msBetween(pressed, Clock::now());
  const bool latched = waitFor([&] { return rig->safety().latched(); }, milliseconds{1000});
  const double latched_ms = msBetween(pressed, Clock::now());
  done = true;
  controller.join();
  ASSERT_TRUE(stimulated && still) << "the bike stimulated until the button";
  ASSERT_TRUE(off);
  std::printf(
      "[ measured ] e-stop on the bus -> bike status off %.1f ms (goal <= 50 ms); "
      "controller's layer latched within %.1f ms\n",
      off_ms, latched_ms);
  EXPECT_TRUE(latched);
  EXPECT_EQ(rig->safety().fault(), session::StopCause::emergency_stop);
  EXPECT_FALSE(rig->clearSafetyStop()) << "an e-stop is the user's to clear";
  EXPECT_LT(off_ms, 500.0);
  // the bike's latch holds against commands, until a start
  rig->stimulator().apply(stimulatingCommand());
  std::this_thread::sleep_for(milliseconds{100});
  EXPECT_FALSE(bikeStimulates(rig->stimulator()));
}

}  // namespace

namespace {

TEST_F(DdsBikeSim, InjectedCrankFaultsReachTheControllerWhichKeepsOnlyNewerSamples) {
  const int domain = domainFor(4);
  ChildProcess bike(
      bikeSimArgs(domain, {"--drop", "0.2", "--duplicate", "0.3", "--reorder", "0.2", "--delay",
                           "20", "--seed", "7", "--disconnect-at", "2.0"}));
  auto rig = makeRig(domain);
  ASSERT_NE(rig, nullptr);
  rig->prepareSession(0.0);
  const auto first = rig->sensor().stats();
  const auto t0 = Clock::now();
  std::uint64_t previous_sequence = 0;
  bool increasing = true;
  while (msBetween(t0, Clock::now()) < 1000.0) {
    const auto s = rig->sensor().stats();
    increasing = increasing && s.newest_sequence >= previous_sequence;
    previous_sequence = s.newest_sequence;
    std::this_thread::sleep_for(milliseconds{2});
  }
  const auto last = rig->sensor().stats();
  const double sent = static_cast<double>(last.newest_sequence - first.newest_sequence);
  const double received = static_cast<double>(last.received - first.received);
  const double discarded = static_cast<double>(last.discarded - first.discarded);
  std::printf(
      "[ measured ] with faults: %.0f samples taken by the bike, %.0f received, %.0f "
      "discarded (duplicates / reordered)\n",
      sent, received, discarded);
  EXPECT_TRUE(increasing) << "the newest sample's sequence never goes back";
  // about 0.8 x (1 + 0.3) of the taken samples arrive; some duplicates and late ones dropped
  EXPECT_GT(received, 0.8 * sent);
  EXPECT_LT(received, 1.4 * sent);
  EXPECT_GT(discarded, 0.1 * sent);
  // the crank writer leaves at 2.0 s: no reading, the writer unmatched
  ASSERT_TRUE(
      waitFor([&] { return rig->sensor().stats().matched_writers == 0; }, milliseconds{3000}));
  EXPECT_FALSE(rig->sensor().latest());
}

TEST(DdsBikeSimOptions, BadOptionsAreOneLineAndExitCode2) {
  const fs::path err = fs::temp_directory_path() / ("fes_bike_sim_err_" + std::to_string(getpid()));
  for (const std::string args :
       {"--drop 2", "--domain 300", "--domain x", "--delay -1", "--freeze-at nan",
        "--dds-profile /nonexistent.xml", "--rider nobody", "--bogus 1", "--seed"}) {
    const std::string command =
        std::string(FES_BIKE_SIM_BIN) + " " + args + " --duration 1 2>" + err.string();
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << args;
    EXPECT_EQ(WEXITSTATUS(status), 2) << args;
    std::ifstream in(err);
    std::string line, rest;
    std::getline(in, line);
    std::getline(in, rest, '\0');
    EXPECT_EQ(line.rfind("fescycle-bike-sim: ", 0), 0u) << args << ": " << line;
    EXPECT_TRUE(rest.empty()) << args << ": more than one line: " << rest;
  }
  fs::remove(err);
}

}  // namespace
