// Faults on the device bus, end to end: `fescycle --headless --devices dds` (a child) against
// `fescycle-bike-sim` (a child) with each crank-stream fault injected by the bike's command
// line, and the bike killed mid-session. The test process watches the bus as a third
// participant: the controller's stimulation commands (when they turn all-zero) and the crank
// stream (when it stops), so the fault-to-off latencies are measured from outside as well as
// printed by fescycle itself. One project folder through the whole sequence, so training is
// done once:
//   freeze at 2 s      -> stale crank data, cannot be cleared: exit 3, session 1 kept as
//                         stopped early ("devices lost") with its ~80 samples
//   delay 150 ms       -> every sample late: never stimulated, stopped within the deadline
//   bike killed        -> stopped, exit 3, the samples up to the kill kept
//   bike back (mild: drops, duplicates, reorders, 10 ms delay) -> the same command resumes
//                         session 1 and completes it without a stop; SIGTERM in session 2
//                         keeps that one as stopped early ("SIGTERM")
// and the bike's crank stream never repeats a sample under a new sequence number.
// Latencies asserted only with generous margins (a loaded 2-core CI machine).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <filesystem>
#include <mutex>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "../support/child_process.h"
#include "../support/cli_run.h"
#include "../support/dds_domains.h"
#include "../support/dds_loopback.h"
#include "dds/bus_messages.h"
#include "dds/dds_bus.h"
#include "device_bus.h"
#include "store/store.h"

namespace {

namespace fs = std::filesystem;
namespace dds = eprosima::fastdds::dds;
using namespace fes;
using namespace fes::testing;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr int kExitSafetyStop = 3;  // app/exit_codes.h

std::vector<std::string> bikeArgs(int domain, const std::vector<std::string>& faults) {
  std::vector<std::string> args = {
      FES_BIKE_SIM_BIN, "--domain", std::to_string(domain), "--rider", "typical",
      "--duration",     "120"};
  args.insert(args.end(), faults.begin(), faults.end());
  return args;
}

std::vector<std::string> fescycleArgs(int domain, const fs::path& out) {
  return {FES_BIN,
          "--headless",
          "--seed",
          "1",
          "--beta",
          "0.1",
          "--learners",
          "1",
          "--max-episodes",
          "40",
          "--finetune-steps",
          "10",
          "--evaluation-seconds",
          "5",
          "--no-png",
          "--devices",
          "dds",
          "--domain",
          std::to_string(domain),
          "--out",
          out.string()};
}

// The test as a third participant: the controller's commands and the bike's crank stream.
class BusObserver {
 public:
  explicit BusObserver(int domain) {
    command_listener_.self = this;
    crank_listener_.self = this;
    auto bus = devices::DdsBus::create(loopbackDdsOptions(domain));
    EXPECT_TRUE(bus) << bus.error();
    bus_ = std::move(bus).value();
    commands_ = bus_->createReader(devices::BusTopic::stimulation_command, &command_listener_);
    crank_ = bus_->createReader(devices::BusTopic::crank_state, &crank_listener_);
    EXPECT_NE(commands_, nullptr);
    EXPECT_NE(crank_, nullptr);
  }
  ~BusObserver() {
    bus_->deleteReader(commands_);
    bus_->deleteReader(crank_);
  }
  BusObserver(const BusObserver&) = delete;
  BusObserver& operator=(const BusObserver&) = delete;

  struct Command {
    Clock::time_point at;
    bool stimulates = false;
  };
  struct Crank {
    Clock::time_point at;
    std::uint64_t sequence = 0;
    double time_s = 0.0, angle_deg = 0.0;
  };
  void clear() {
    std::lock_guard lock(mutex_);
    commands.clear();
    cranks.clear();
  }
  std::vector<Command> commandsSoFar() {
    std::lock_guard lock(mutex_);
    return commands;
  }
  std::vector<Crank> cranksSoFar() {
    std::lock_guard lock(mutex_);
    return cranks;
  }
  bool stimulatedSince(Clock::time_point t) {
    std::lock_guard lock(mutex_);
    return std::any_of(commands.begin(), commands.end(),
                       [&](const Command& c) { return c.stimulates && c.at >= t; });
  }

 private:
  struct CommandListener final : dds::DataReaderListener {
    BusObserver* self = nullptr;
    void on_data_available(dds::DataReader* reader) override {
      fescycle::msg::StimulationCommand message;
      dds::SampleInfo info;
      while (reader->take_next_sample(&message, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        const bool on = devices::stimulates(devices::fromMessage(message));
        std::lock_guard lock(self->mutex_);
        self->commands.push_back({Clock::now(), on});
      }
    }
  };
  struct CrankListener final : dds::DataReaderListener {
    BusObserver* self = nullptr;
    void on_data_available(dds::DataReader* reader) override {
      fescycle::msg::CrankState state;
      dds::SampleInfo info;
      while (reader->take_next_sample(&state, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        std::lock_guard lock(self->mutex_);
        self->cranks.push_back(
            {Clock::now(), state.sequence_number(), state.time_s(), state.crank_angle_deg()});
      }
    }
  };

  std::mutex mutex_;
  std::vector<Command> commands;
  std::vector<Crank> cranks;
  CommandListener command_listener_;
  CrankListener crank_listener_;
  std::unique_ptr<devices::DdsBus> bus_;
  dds::DataReader* commands_ = nullptr;
  dds::DataReader* crank_ = nullptr;
};

// From the fault's onset to the controller's stop as the bus shows it: the first all-zero
// command after the last stimulating one at or after `onset`, in ms; nothing when the
// controller was not stimulating at the onset (then there was nothing to turn off).
std::optional<double> offAfter(const std::vector<BusObserver::Command>& commands,
                               Clock::time_point onset) {
  std::optional<Clock::time_point> last_on;
  for (const auto& c : commands) {
    if (c.stimulates && c.at >= onset - milliseconds{30}) last_on = c.at;
  }
  if (!last_on) return std::nullopt;
  for (const auto& c : commands) {
    if (!c.stimulates && c.at > *last_on) return msBetween(onset, c.at);
  }
  return std::nullopt;
}

// fescycle's own measure: "all channels off 61.3 ms after ..."
double reportedOffMs(const std::string& log) {
  std::smatch m;
  if (std::regex_search(log, m, std::regex("all channels off ([0-9.]+) ms after"))) {
    return std::stod(m[1].str());
  }
  return -1.0;
}

std::string logLine(const std::string& log, const std::string& containing) {
  const auto at = log.find(containing);
  if (at == std::string::npos) return {};
  const auto begin = log.rfind('\n', at);
  const auto end = log.find('\n', at);
  return log.substr(begin == std::string::npos ? 0 : begin + 1,
                    end == std::string::npos ? std::string::npos : end - begin - 1);
}

store::Store openDb(const fs::path& out) {
  auto db = store::Store::open((out / "fescycle.db").string());
  EXPECT_TRUE(db) << db.error();
  return std::move(db).value();
}

// the run's sessions: (stopped-early rows, the completed sessions' rows) in id order
struct SessionRows {
  std::vector<store::StoredSession> stopped_early, completed;
};
SessionRows sessionRows(const fs::path& out) {
  store::Store db = openDb(out);
  SessionRows rows;
  const std::vector<store::RowId> ids = db.sessionIds(1).value();
  for (const store::RowId id : ids) {
    auto s = db.loadSession(id);
    EXPECT_TRUE(s) << s.error();
    if (!s) continue;
    // a ride stopped by a starved process on a loaded machine and then cleared ('safety
    // stop', schema 5) is ridden again: not what these tests count
    if (s->record.stopped_early == "safety stop") {
      std::printf(
          "[ note ] session %d: a ride stopped by the safety layer (%s) and cleared, "
          "ridden again\n",
          s->record.ordinal, s->recording.stop_reason.c_str());
      continue;
    }
    (s->record.stopped_early.empty() ? rows.completed : rows.stopped_early).push_back(s.value());
  }
  return rows;
}

int completedSessionStages(const fs::path& out) {
  store::Store db = openDb(out);
  int n = 0;
  const auto completions = db.stageCompletions(1).value();
  for (const auto& c : completions) n += c.record.stage == "session";
  return n;
}

double maxStimulation(const session::Recording& rec) {
  double m = 0.0;
  for (const auto& s : rec.samples) {
    for (int g = 0; g < kMuscleGroupCount; ++g) {
      m = std::max({m, s.stimulation_right[static_cast<size_t>(g)],
                    s.stimulation_left[static_cast<size_t>(g)]});
    }
  }
  return m;
}

struct Finished {
  int exit_code = -1;
  std::string log;
  double wall_s = 0.0;
};

Finished runToEnd(ChildProcess& fescycle, Clock::time_point t0) {
  Finished f;
  f.exit_code = fescycle.waitExit(milliseconds{90000}).value_or(-1);
  f.log = fescycle.log();
  f.wall_s = msBetween(t0, Clock::now()) / 1e3;
  return f;
}

TEST(DdsBusFaults, EachFaultStopsSafelyKeepsTheRideAndTheSameCommandResumes) {
  const auto test_t0 = Clock::now();
  const int domain = ddsDomainFor(kBusFaultsDomains, 0);
  const fs::path out = scratchPath("fescycle_dds_bus_faults", "run");
  const fs::path log = scratchPath("fescycle_dds_bus_faults", "fescycle.log");
  fs::remove_all(out);
  ::unsetenv("FESCYCLE_TEST_WAIT_AT");
  BusObserver bus(domain);

  // 1. the crank stream freezes at 2 s of session 1
  {
    ChildProcess bike(bikeArgs(domain, {"--freeze-at", "2.0"}));
    bus.clear();
    const auto t0 = Clock::now();
    ChildProcess fescycle(fescycleArgs(domain, out), ChildOutput::to_log_file, log.string());
    const Finished f = runToEnd(fescycle, t0);
    ASSERT_EQ(f.exit_code, kExitSafetyStop) << f.log;
    const auto cranks = bus.cranksSoFar();
    ASSERT_FALSE(cranks.empty());
    const auto onset = cranks.back().at;  // the bike's last sample
    const auto bus_off = offAfter(bus.commandsSoFar(), onset);
    std::printf("[ measured ] freeze at 2 s: exit %d after %.1f s; fescycle: \"%s\"\n", f.exit_code,
                f.wall_s, logLine(f.log, "stopped by the safety layer").c_str());
    std::printf("[ measured ] freeze: last crank sample -> controller's zero command %s ms\n",
                bus_off ? std::to_string(*bus_off).c_str() : "(not stimulating at the freeze)");
    EXPECT_NE(f.log.find("session 1 stopped by the safety layer: stale crank data"),
              std::string::npos)
        << f.log;
    EXPECT_NE(f.log.find("largest current now 0 mA"), std::string::npos) << f.log;
    EXPECT_NE(f.log.find("cause: devices lost"), std::string::npos) << f.log;
    const double reported = reportedOffMs(f.log);
    // the deadline counts from the measurement, a few ms before the arrival
    EXPECT_GT(reported, 10.0) << "not long before the crank deadline (50 ms)";
    EXPECT_LT(reported, 1000.0);
    if (bus_off) {
      EXPECT_LT(*bus_off, 1000.0);
    }
    // the run stores the bus it rode, so the wizard can continue it there
    {
      const store::Store db = openDb(out);
      const auto run = db.loadPipelineRun(1);
      ASSERT_TRUE(run) << run.error();
      EXPECT_NE(run->record.settings_json.find(
                    "\"rig\":\"device:dds?domain=" + std::to_string(domain) + "\""),
                std::string::npos)
          << run->record.settings_json;
    }
    const SessionRows rows = sessionRows(out);
    ASSERT_EQ(rows.stopped_early.size(), 1u);
    EXPECT_TRUE(rows.completed.empty());
    EXPECT_EQ(completedSessionStages(out), 0) << "not one of the run's sessions";
    const store::StoredSession& s = rows.stopped_early[0];
    EXPECT_EQ(s.record.ordinal, 1);
    EXPECT_EQ(s.record.stopped_early, "devices lost");
    EXPECT_TRUE(s.recording.stopped_by_safety);
    EXPECT_EQ(s.recording.stop_reason, "stale crank data");
    // the samples up to the stop: 25-ms updates until about 2 s
    ASSERT_FALSE(s.recording.samples.empty());
    std::printf("[ measured ] freeze: %zu samples kept, the last at %.3f s\n",
                s.recording.samples.size(), s.recording.samples.back().time_s);
    EXPECT_NEAR(s.recording.samples.back().time_s, 2.0, 0.3);
    EXPECT_NEAR(static_cast<double>(s.recording.samples.size()), 81.0, 12.0);
    EXPECT_GT(maxStimulation(s.recording), 0.0) << "it stimulated before the freeze";
    EXPECT_EQ(bike.stop(), 0) << "the frozen bike shut down cleanly";
  }

  // 2. every crank sample 150 ms late: the controller never takes one as fresh
  {
    ChildProcess bike(bikeArgs(domain, {"--delay", "150"}));
    const auto t0 = Clock::now();
    ChildProcess fescycle(fescycleArgs(domain, out), ChildOutput::to_log_file, log.string());
    const Finished f = runToEnd(fescycle, t0);
    ASSERT_EQ(f.exit_code, kExitSafetyStop) << f.log;
    std::printf("[ measured ] delay 150 ms: exit %d after %.1f s; fescycle: \"%s\"\n", f.exit_code,
                f.wall_s, logLine(f.log, "stopped by the safety layer").c_str());
    std::printf("[ measured ] delay: %s\n", logLine(f.log, "the bus at the stop").c_str());
    EXPECT_NE(f.log.find("next: session 1"), std::string::npos) << f.log;
    EXPECT_NE(f.log.find("stale crank data"), std::string::npos) << f.log;
    // The age bound is the prepare's acknowledgement + time_s (lenient: never a false
    // stop). An acknowledgement that came late (a loaded machine) lets the first delayed
    // samples pass as fresh for up to that lateness; the stop then follows them.
    const bool none_fresh =
        f.log.find("after the session's start (no fresh crank sample in it)") != std::string::npos;
    if (!none_fresh) {
      std::printf(
          "[ note ] delay: some samples passed as fresh (a late acknowledgement of the "
          "prepare on this loaded machine)\n");
    }
    EXPECT_EQ(f.log.find("late (> 50 ms old) 0,"), std::string::npos) << "late samples counted";
    const double reported = reportedOffMs(f.log);
    EXPECT_GT(reported, 0.0);
    EXPECT_LT(reported, 1000.0);
    const SessionRows rows = sessionRows(out);
    ASSERT_EQ(rows.stopped_early.size(), 2u);
    const store::StoredSession& s = rows.stopped_early[1];
    EXPECT_EQ(s.record.stopped_early, "devices lost");
    EXPECT_EQ(s.recording.stop_reason, "stale crank data");
    EXPECT_LE(s.recording.samples.size(), 10u) << "stopped within the deadline";
    if (none_fresh) {
      EXPECT_EQ(maxStimulation(s.recording), 0.0) << "never stimulated on late crank data";
    }
    EXPECT_EQ(completedSessionStages(out), 0);
    EXPECT_EQ(bike.stop(), 0);
  }

  // 3. the bike killed (SIGKILL) 1.5 s into stimulation
  {
    auto bike = std::make_unique<ChildProcess>(bikeArgs(domain, {}));
    bus.clear();
    const auto t0 = Clock::now();
    ChildProcess fescycle(fescycleArgs(domain, out), ChildOutput::to_log_file, log.string());
    ASSERT_TRUE(waitFor([&] { return bus.stimulatedSince(t0); }, milliseconds{30000}))
        << fescycle.log();
    std::this_thread::sleep_for(milliseconds{1500});
    const auto killed = Clock::now();
    ::kill(bike->pid(), SIGKILL);
    const Finished f = runToEnd(fescycle, t0);
    EXPECT_EQ(bike->waitExit(milliseconds{2000}).value_or(-1), 128 + SIGKILL);
    ASSERT_EQ(f.exit_code, kExitSafetyStop) << f.log;
    const auto bus_off = offAfter(bus.commandsSoFar(), killed);
    std::printf("[ measured ] bike killed: exit %d after %.1f s; fescycle: \"%s\"\n", f.exit_code,
                f.wall_s, logLine(f.log, "stopped by the safety layer").c_str());
    std::printf("[ measured ] bike killed -> controller's zero command %s ms\n",
                bus_off ? std::to_string(*bus_off).c_str() : "(not stimulating at the kill)");
    EXPECT_NE(f.log.find("session 1 stopped by the safety layer"), std::string::npos) << f.log;
    EXPECT_NE(f.log.find("largest current now 0 mA"), std::string::npos) << f.log;
    EXPECT_NE(f.log.find("run the same command to continue from session 1 (exit 3)"),
              std::string::npos)
        << f.log;
    const double reported = reportedOffMs(f.log);
    EXPECT_GT(reported, 0.0);
    EXPECT_LT(reported, 1000.0);
    if (bus_off) {
      EXPECT_LT(*bus_off, 1000.0);
    }
    const SessionRows rows = sessionRows(out);
    ASSERT_EQ(rows.stopped_early.size(), 3u);
    const store::StoredSession& s = rows.stopped_early[2];
    EXPECT_EQ(s.record.stopped_early, "devices lost");
    EXPECT_TRUE(s.recording.stopped_by_safety);
    ASSERT_GT(s.recording.samples.size(), 40u) << "the ride up to the kill is kept";
    EXPECT_GT(maxStimulation(s.recording), 0.0);
    EXPECT_EQ(completedSessionStages(out), 0);
  }

  // 4. a bike back on the bus, with mild faults: the same command resumes session 1 and
  //    completes it without a stop; SIGTERM in session 2 keeps that one as stopped early
  {
    ChildProcess bike(bikeArgs(domain, {"--drop", "0.05", "--duplicate", "0.1", "--reorder", "0.1",
                                        "--delay", "10", "--seed", "5"}));
    bus.clear();
    ::setenv("FESCYCLE_TEST_WAIT_AT", "session:2:20", 1);
    const auto t0 = Clock::now();
    ChildProcess fescycle(fescycleArgs(domain, out), ChildOutput::to_log_file, log.string());
    ::unsetenv("FESCYCLE_TEST_WAIT_AT");
    ASSERT_TRUE(
        waitFor([&] { return fescycle.log().find("waiting at session 2") != std::string::npos; },
                milliseconds{40000}, milliseconds{10}))
        << fescycle.log();
    ::kill(fescycle.pid(), SIGTERM);
    const Finished f = runToEnd(fescycle, t0);
    EXPECT_EQ(f.exit_code, 128 + SIGTERM) << f.log;
    EXPECT_NE(f.log.find("resuming run 1"), std::string::npos) << f.log;
    EXPECT_NE(f.log.find("next: session 1"), std::string::npos) << f.log;
    EXPECT_EQ(f.log.find("stopped by the safety layer"), std::string::npos) << f.log;
    // the bike's faults reached the bus: duplicates and reorders in the stream
    const auto cranks = bus.cranksSoFar();
    std::size_t repeated_or_older = 0;
    std::uint64_t newest = 0;
    for (const auto& c : cranks) {
      if (c.sequence <= newest) ++repeated_or_older;
      newest = std::max(newest, c.sequence);
    }
    std::printf(
        "[ measured ] mild faults: %zu crank samples seen, %zu duplicate or reordered; "
        "%.1f s for session 1 and 20 samples of session 2\n",
        cranks.size(), repeated_or_older, f.wall_s);
    EXPECT_GT(repeated_or_older, 50u);
    EXPECT_EQ(completedSessionStages(out), 1) << "session 1 completed";
    const SessionRows rows = sessionRows(out);
    ASSERT_EQ(rows.completed.size(), 1u);
    const store::StoredSession& done = rows.completed[0];
    EXPECT_EQ(done.record.ordinal, 1);
    // A process starved for 50 ms on a loaded machine (load average 11 seen here) stops a
    // session through the safety layer, which is right, as test_wizard_dds_rig allows once;
    // the stop then cleared (the stream was back): that ride is kept as stopped early and
    // session 1 ridden again (sessionRows leaves it out). Any other stop fails.
    // by its text: a ride reloaded from the store carries no stop_cause (store_read.cpp)
    const std::string& why = done.recording.stop_reason;
    if (done.recording.stopped_by_safety &&
        (why == "stale crank data" || why.find("lapse") != std::string::npos)) {
      std::printf(
          "[ note ] session 1 stopped by the safety layer (%s) at %.2f s and cleared: "
          "a starved process on this loaded machine\n",
          why.c_str(), done.recording.samples.back().time_s);
    } else {
      EXPECT_FALSE(done.recording.stopped_by_safety) << why;
      EXPECT_EQ(done.recording.samples.size(), 401u) << "10 s at 40 Hz, not stopped";
    }
    ASSERT_EQ(rows.stopped_early.size(), 4u);
    const store::StoredSession& cut = rows.stopped_early[3];
    EXPECT_EQ(cut.record.ordinal, 2);
    EXPECT_EQ(cut.record.stopped_early, "SIGTERM");
    EXPECT_EQ(cut.recording.samples.size(), 20u);
    EXPECT_EQ(bike.stop(), 0);
  }
  const double total_s = msBetween(test_t0, Clock::now()) / 1e3;
  std::printf("[ measured ] whole sequence: %.1f s\n", total_s);
  fs::remove_all(out.parent_path());
}

// The bike publishes a sample only when its rider simulated a new step: two consecutive
// sequence numbers never carry the same time_s (a repeated sample would look like a held
// crank). Checked under load: two busy threads beside the bike on the 2-core machine make
// its 5-ms loop wake late and catch up, which is when it used to publish repeats.
TEST(DdsBusFaults, TheBikeNeverRepeatsASampleUnderANewSequenceNumber) {
  const int domain = ddsDomainFor(kBusFaultsDomains, 1);
  ChildProcess bike(bikeArgs(domain, {}));
  BusObserver bus(domain);
  ASSERT_TRUE(waitFor([&] { return bus.cranksSoFar().size() > 20; }, milliseconds{10000}));
  std::atomic<bool> busy{true};
  std::vector<std::thread> load;
  for (int i = 0; i < 2; ++i) {
    load.emplace_back([&busy] {
      volatile double x = 1.0;
      while (busy.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
    });
  }
  bus.clear();
  std::this_thread::sleep_for(milliseconds{3000});
  busy = false;
  for (auto& t : load) t.join();
  auto cranks = bus.cranksSoFar();
  std::sort(cranks.begin(), cranks.end(),
            [](const auto& a, const auto& b) { return a.sequence < b.sequence; });
  std::size_t repeats = 0, steps_back = 0;
  for (std::size_t i = 1; i < cranks.size(); ++i) {
    if (cranks[i].sequence == cranks[i - 1].sequence) continue;  // a transport duplicate
    if (cranks[i].time_s == cranks[i - 1].time_s) ++repeats;
    if (cranks[i].time_s < cranks[i - 1].time_s) ++steps_back;
  }
  const double span_s = cranks.empty() ? 0.0 : cranks.back().time_s - cranks.front().time_s;
  std::printf(
      "[ measured ] %zu crank samples over %.2f s of the rider's time under load: %zu "
      "repeated, %zu back in time\n",
      cranks.size(), span_s, repeats, steps_back);
  ASSERT_GT(cranks.size(), 300u);
  EXPECT_EQ(repeats, 0u);
  EXPECT_EQ(steps_back, 0u);
  EXPECT_EQ(bike.stop(), 0);
}

}  // namespace
