// `fescycle --headless --out DIR` on SIGTERM / SIGINT during a session: all channels are
// stopped first (the safety layer's emergency path, with the cause "interrupted by
// SIGINT"), then the run ends with exit 128 + N (143 / 130), the completed sessions intact
// in the project, the interrupted session's samples so far kept IN THE PROJECT as a
// stopped-early session (schema 4) with its cause (SIGTERM / SIGINT) and its safety stop,
// not counted as one of the run's sessions; a rerun of the same command rides the
// interrupted session again and completes with exactly ten sessions, and the fine-tuning
// uses the transitions of those ten only. The signal is sent from this process while the
// session thread waits, stimulating, at a known sample (FESCYCLE_TEST_WAIT_AT,
// app/headless_command.cpp). Reduced budget as test_headless_resume.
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
    "1",          "--max-episodes", "40", "--finetune-steps", "10",  "--evaluation-seconds",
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

// The run's session rows: the completed ones (a stage's output) and the stopped-early ones
struct SessionRows {
  std::vector<fes::store::StoredSession> completed, stopped_early;
};
SessionRows sessionRows(const fs::path& out) {
  fes::store::Store db = openDb(out);
  SessionRows rows;
  const std::vector<fes::store::RowId> ids = db.sessionIds(1).value();
  for (const auto id : ids) {
    auto s = db.loadSession(id);
    EXPECT_TRUE(s) << s.error();
    if (!s) continue;
    (s->record.stopped_early.empty() ? rows.completed : rows.stopped_early).push_back(s.value());
  }
  return rows;
}

// The interrupted ride kept in the project: session `ordinal`, its `samples` samples
// (stimulating at the last one: the hook waits while stimulating), the signal as its cause
// and the layer's emergency stop as what stopped it; no transitions, no stage completion.
void expectInterruptedRide(const fs::path& out, const fes::store::StoredSession& s, int ordinal,
                           int samples, const std::string& cause) {
  EXPECT_EQ(s.record.ordinal, ordinal);
  EXPECT_EQ(s.record.stopped_early, cause);
  EXPECT_TRUE(s.recording.stopped_by_safety);
  EXPECT_EQ(s.recording.stop_reason, "emergency stop: interrupted by " + cause);
  ASSERT_EQ(s.recording.samples.size(), static_cast<size_t>(samples));
  double last_stimulation = 0.0;
  for (int g = 0; g < fes::kMuscleGroupCount; ++g) {
    last_stimulation += s.recording.samples.back().stimulation_right[static_cast<size_t>(g)] +
                        s.recording.samples.back().stimulation_left[static_cast<size_t>(g)];
  }
  EXPECT_GT(last_stimulation, 0.0) << "the hook waits while stimulating";
  EXPECT_NEAR(s.recording.samples.back().time_s, (samples - 1) * 0.025, 1e-9);
  fes::store::Store db = openDb(out);
  EXPECT_TRUE(db.transitions(s.id).value().empty()) << "never fine-tuning data";
  const auto completions = db.stageCompletions(1).value();
  for (const auto& c : completions) {
    EXPECT_FALSE(c.record.output_id && *c.record.output_id == s.id && c.record.stage == "session")
        << "not a completed session";
  }
  EXPECT_FALSE(fs::exists(out / "interrupted")) << "the project keeps it; no side files";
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
  EXPECT_NE(term.err.find("60 samples to "), std::string::npos) << term.err;
  EXPECT_NE(term.err.find("kept in the project as stopped-early session"), std::string::npos)
      << term.err;
  {
    const SessionRows rows = sessionRows(out);
    EXPECT_EQ(rows.completed.size(), 1u) << "session 1 completed";
    ASSERT_EQ(rows.stopped_early.size(), 1u) << "session 2 kept as stopped early";
    expectInterruptedRide(out, rows.stopped_early[0], 2, 60, "SIGTERM");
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
  std::vector<fes::store::RowId> before;
  std::vector<std::string> before_csv;
  {
    const SessionRows rows = sessionRows(out);
    ASSERT_EQ(rows.stopped_early.size(), 2u);
    expectInterruptedRide(out, rows.stopped_early[1], 4, 100, "SIGINT");
    EXPECT_EQ(rows.completed.size(), 3u) << "sessions 1-3 committed, session 4 stopped early";
    for (const auto& s : rows.completed) {
      // ridden whole (a session may end on its own safety stop, e.g. a crank stall on
      // this reduced budget), never by the signal
      EXPECT_EQ(s.recording.stop_reason.find("interrupted"), std::string::npos)
          << s.recording.stop_reason;
      before.push_back(s.id);
      before_csv.push_back(fes::session::toCsv(s.recording));
    }
  }
  // the same command once more completes the run, sessions 1-3 untouched
  const Interrupted done = runAndSignal(out, "", 0);
  ASSERT_EQ(done.exit_code, 0) << done.err;
  EXPECT_NE(done.err.find("next: session 4"), std::string::npos) << done.err;
  const SessionRows rows = sessionRows(out);
  ASSERT_EQ(rows.completed.size(), 10u + 2u + 6u);  // ten sessions, two evaluations, six checks
  EXPECT_EQ(rows.stopped_early.size(), 2u) << "the interrupted rides stay kept";
  for (size_t k = 0; k < before.size(); ++k) {
    EXPECT_EQ(rows.completed[k].id, before[k]);
    EXPECT_EQ(fes::session::toCsv(rows.completed[k].recording), before_csv[k])
        << "session " << k + 1 << " untouched";
  }
  // exactly ten sessions completed, and the fine-tuning ran on their transitions only
  fes::store::Store db = openDb(out);
  std::size_t ten_sessions_transitions = 0;
  int session_stages = 0;
  std::string finetune_summary;
  const auto completions = db.stageCompletions(1).value();
  for (const auto& c : completions) {
    if (c.record.stage == "session") {
      ++session_stages;
      ten_sessions_transitions += db.transitions(*c.record.output_id).value().size();
    }
    if (c.record.stage == "finetuning") finetune_summary = c.record.summary;
  }
  EXPECT_EQ(session_stages, 10);
  // one row per leg and step; the summary counts the per-leg transitions
  std::printf("fine-tuning: \"%s\"; the ten sessions hold %zu transition rows\n",
              finetune_summary.c_str(), ten_sessions_transitions);
  EXPECT_NE(
      finetune_summary.find(" on " + std::to_string(ten_sessions_transitions) + " transitions"),
      std::string::npos)
      << finetune_summary;
  EXPECT_TRUE(fs::exists(out / "report.json"));
}

}  // namespace
