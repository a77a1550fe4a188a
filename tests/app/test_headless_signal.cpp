// `fescycle --headless --out DIR` on SIGTERM / SIGINT during a session: all channels are
// stopped first (the safety layer's emergency path, with the cause "interrupted by
// SIGINT"), then the run ends with exit 128 + N (143 / 130), the completed sessions intact
// in the project, the interrupted session's samples so far kept in DIR/interrupted/ with
// its stop cause and the all-zero command the stimulator was left with; a rerun of the
// same command rides the interrupted session again and completes. The signal is sent from
// this process while the session thread waits, stimulating, at a known sample
// (FESCYCLE_TEST_WAIT_AT, app/headless_command.cpp). Reduced budget as test_headless_resume.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/cli_run.h"
#include "session/recording_csv.h"
#include "store/store.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::vector<std::string> kBudget = {
    "--headless", "--seed",         "1",  "--beta",           "0.1", "--learners",
    "1",          "--max-episodes", "10", "--finetune-steps", "10",  "--evaluation-seconds",
    "5",          "--no-png"};

struct Interrupted {
  int exit_code = -1;
  double signal_to_exit_ms = -1.0;
  std::string err;
};

// Starts fescycle with the budget and `--out out`; when `wait_at` is given, waits for the
// hook's line on stderr, sends `signal` and waits for the exit.
Interrupted runAndSignal(const fs::path& out, const std::string& wait_at, int signal) {
  const fs::path io = out.parent_path() / (out.filename().string() + "_io");
  fs::create_directories(io);
  const fs::path err_path = io / "stderr.txt";
  fs::remove(err_path);  // an earlier run's hook line must not be mistaken for this one's
  std::vector<std::string> args = {FES_BIN};
  args.insert(args.end(), kBudget.begin(), kBudget.end());
  args.insert(args.end(), {"--out", out.string()});
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int out_fd = ::open((io / "stdout.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(err_fd, 2);
    ::dup2(out_fd, 1);
    if (wait_at.empty()) {
      ::unsetenv("FESCYCLE_TEST_WAIT_AT");
    } else {
      ::setenv("FESCYCLE_TEST_WAIT_AT", wait_at.c_str(), 1);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  Interrupted r;
  if (pid < 0) return r;
  Clock::time_point sent{};
  if (!wait_at.empty()) {
    const auto give_up = Clock::now() + std::chrono::seconds(120);
    while (fes::testing::slurp(err_path).find("FESCYCLE_TEST_WAIT_AT: waiting") ==
               std::string::npos &&
           Clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    sent = Clock::now();
    ::kill(pid, signal);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!wait_at.empty()) {
    r.signal_to_exit_ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = fes::testing::slurp(err_path);
  return r;
}

fes::store::Store openDb(const fs::path& out) {
  auto db = fes::store::Store::open((out / "fescycle.db").string());
  EXPECT_TRUE(db) << db.error();
  return std::move(db).value();
}

// The interrupted ride kept in DIR/interrupted: its stop cause, and the command left
void expectInterruptedRide(const fs::path& out, const std::string& stage, int samples,
                           const std::string& cause) {
  const fs::path json = out / "interrupted" / (stage + ".json");
  ASSERT_TRUE(fs::exists(json)) << json;
  const auto meta = nlohmann::json::parse(fes::testing::slurp(json));
  EXPECT_EQ(meta["stop_reason"], "emergency stop: interrupted by " + cause);
  EXPECT_EQ(meta["samples"], samples);
  EXPECT_EQ(meta["committed_to_project"], false);
  ASSERT_EQ(meta["command_after_stop"].size(), 6u);
  for (const auto& channel : meta["command_after_stop"]) {
    EXPECT_EQ(channel["current_mA"], 0.0);
    EXPECT_EQ(channel["pulse_width_us"], 0.0);
  }
  // the samples so far: a header and one row each, stimulating before the stop
  std::istringstream csv(fes::testing::slurp(out / "interrupted" / (stage + ".csv")));
  std::string line;
  int rows = 0;
  double last_stimulation = 0.0;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("time_s,crank_angle_deg,cadence_rpm", 0), 0u) << line;
  while (std::getline(csv, line)) {
    if (line.empty() || line[0] == '#') continue;
    ++rows;
    std::istringstream fields(line);
    std::string field;
    double sum = 0.0;
    for (int column = 0; std::getline(fields, field, ',') && column < 9; ++column) {
      if (column >= 3) sum += std::stod(field);
    }
    last_stimulation = sum;
  }
  EXPECT_EQ(rows, samples);
  EXPECT_GT(last_stimulation, 0.0) << "the hook waits while stimulating";
}

TEST(HeadlessSignal, StopsFirstKeepsTheDataAndTheRerunCompletes) {
  const fs::path out = fes::testing::scratchPath("fescycle_headless_signal", "run");
  fs::remove_all(out);
  // SIGTERM in session 2, sample 60
  const Interrupted term = runAndSignal(out, "session:2:60", SIGTERM);
  std::printf("SIGTERM in session 2: exit %d, %.1f ms from the signal to the exit\n",
              term.exit_code, term.signal_to_exit_ms);
  EXPECT_EQ(term.exit_code, 143) << term.err;
  EXPECT_NE(term.err.find("SIGTERM: all channels stopped"), std::string::npos) << term.err;
  expectInterruptedRide(out, "session_2", 60, "SIGTERM");
  {
    fes::store::Store db = openDb(out);
    EXPECT_EQ(db.sessionIds(1).value().size(), 1u) << "session 1 kept, nothing of session 2";
  }
  // the rerun rides session 2 again; SIGINT in session 4, sample 100
  const Interrupted sigint = runAndSignal(out, "session:4:100", SIGINT);
  std::printf("SIGINT in session 4: exit %d, %.1f ms from the signal to the exit\n",
              sigint.exit_code, sigint.signal_to_exit_ms);
  EXPECT_EQ(sigint.exit_code, 130) << sigint.err;
  EXPECT_NE(sigint.err.find("resuming run 1"), std::string::npos) << sigint.err;
  EXPECT_NE(sigint.err.find("next: session 2"), std::string::npos) << sigint.err;
  EXPECT_NE(sigint.err.find("SIGINT: all channels stopped"), std::string::npos) << sigint.err;
  EXPECT_NE(sigint.err.find("largest current now 0 mA"), std::string::npos) << sigint.err;
  EXPECT_LT(sigint.signal_to_exit_ms, 5000.0);
  // print the stop latency the binary measured (signal -> all channels stopped)
  if (const auto at = sigint.err.find("all channels stopped "); at != std::string::npos) {
    std::printf("fescycle reported: %s\n",
                sigint.err.substr(at, sigint.err.find(" after the signal", at) - at).c_str());
  }
  expectInterruptedRide(out, "session_4", 100, "SIGINT");
  std::vector<fes::store::RowId> before;
  std::vector<std::string> before_csv;
  {
    fes::store::Store db = openDb(out);
    before = db.sessionIds(1).value();
    EXPECT_EQ(before.size(), 3u) << "sessions 1-3 committed, nothing of session 4";
    for (const auto id : before) {
      const auto s = db.loadSession(id);
      ASSERT_TRUE(s) << s.error();
      // ridden whole (a session may end on its own safety stop, e.g. a crank stall on
      // this reduced budget), never by the signal
      EXPECT_EQ(s->recording.stop_reason.find("interrupted"), std::string::npos)
          << s->recording.stop_reason;
      before_csv.push_back(fes::session::toCsv(s->recording));
    }
  }
  // the same command once more completes the run, sessions 1-3 untouched
  const Interrupted done = runAndSignal(out, "", 0);
  ASSERT_EQ(done.exit_code, 0) << done.err;
  EXPECT_NE(done.err.find("next: session 4"), std::string::npos) << done.err;
  fes::store::Store db = openDb(out);
  const auto ids = db.sessionIds(1).value();
  ASSERT_EQ(ids.size(), 10u + 2u);  // ten sessions, two evaluations
  for (size_t k = 0; k < before.size(); ++k) {
    EXPECT_EQ(ids[k], before[k]);
    EXPECT_EQ(fes::session::toCsv(db.loadSession(ids[k])->recording), before_csv[k])
        << "session " << k + 1 << " untouched";
  }
  EXPECT_TRUE(fs::exists(out / "report.json"));
}

}  // namespace
