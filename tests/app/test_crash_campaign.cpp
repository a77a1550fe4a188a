// Crash campaign: `fescycle --headless --out DIR` is killed with SIGKILL -- as a crash or a
// power cut would -- again and again, each time followed by the same command, until a run
// ends complete. Most kills come from OUTSIDE the process at pseudo-random times (fixed
// seed): the test watches the child's log for the start of the phase it aims at (the line
// of the stage before it, or the resume line naming it) and kills after a random part of
// that phase's length in an uninterrupted run of the same seed. The rest are the test
// hook's deterministic points (FESCYCLE_TEST_KILL_AT, engine/project/test_kill_hook.h)
// inside a stage's database commit and between the steps of moving the report files into
// DIR, which random times rarely hit. Where each kill landed is read from the database
// afterwards (the stage still to do; "write" when every stage is done but the output set is
// not). After each kill the database is checked (integrity, no session twice); after the
// final run the project and DIR are compared with the uninterrupted run: every session,
// transition, pattern and evaluation to the bit, the fine-tuning computed from exactly the
// ten stored sessions' transitions, the same output files byte for byte, nothing left of a
// staging folder, files an older fescycle wrote that this run does not write removed, the
// user's own files kept. Reduced budget (one learner, 10 episodes, 40 CQL steps, 5-s evaluations);
// the seed, every kill and the wall time are printed.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/child_process.h"
#include "../support/cli_run.h"
#include "../support/pipeline_result_bits.h"
#include "../support/project_sql.h"
#include "pipeline/pipeline_output.h"
#include "project/rider_project.h"
#include "project/stages.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using fes::testing::ChildOutput;
using fes::testing::ChildProcess;

constexpr unsigned kCampaignSeed = 20261217;
constexpr auto kRunTimeout = std::chrono::seconds(180);

const std::vector<std::string> kBudget = {
    "--headless", "--seed",         "1",  "--beta",           "0.1", "--learners",
    "1",          "--max-episodes", "40", "--finetune-steps", "40",  "--evaluation-seconds",
    "5",          "--no-png"};

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

fs::path scratch(const std::string& name) {
  return fes::testing::scratchPath("fescycle_crash_campaign", name);
}

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The line `label <summary>` a stage prints when it has committed (its progress lines are
// `label [###...]`).
bool finished(const std::string& log, const std::string& label) {
  for (const std::string& line : linesOf(log)) {
    if (line.size() > label.size() + 1 && line.rfind(label + " ", 0) == 0 &&
        line[label.size() + 1] != '[') {
      return true;
    }
  }
  return false;
}

// The stages of a run in order, as the log names them; "write" = the report files.
std::vector<std::string> phaseOrder() {
  std::vector<std::string> order = {"model", "training"};
  for (int k = 1; k <= 10; ++k) order.push_back("session " + std::to_string(k));
  order.insert(order.end(), {"finetuning", "evaluation", "write"});
  return order;
}

std::string before(const std::string& phase) {
  const auto order = phaseOrder();
  for (std::size_t k = 1; k < order.size(); ++k) {
    if (order[k] == phase) return order[k - 1];
  }
  return "";
}

// The child has begun `phase`: the stage before it committed, or the resume line names it.
bool begun(const std::string& log, const std::string& phase) {
  if (phase == "write" && log.find("writing them again") != std::string::npos) return true;
  if (log.find("; next: " + phase + "\n") != std::string::npos) return true;
  return finished(log, before(phase));
}

// One `fescycle` run on DIR as a child, stdout and stderr in a log file.
class FescycleRun {
 public:
  FescycleRun(const fs::path& out, const std::string& kill_at) : t0_(Clock::now()) {
    std::vector<std::string> args = {FES_BIN};
    args.insert(args.end(), kBudget.begin(), kBudget.end());
    args.insert(args.end(), {"--out", out.string()});
    if (kill_at.empty()) {
      ::unsetenv("FESCYCLE_TEST_KILL_AT");
    } else {
      ::setenv("FESCYCLE_TEST_KILL_AT", kill_at.c_str(), 1);
    }
    const fs::path log = out.parent_path() / (out.filename().string() + ".log");
    child_ = std::make_unique<ChildProcess>(args, ChildOutput::to_log_file, log.string());
    ::unsetenv("FESCYCLE_TEST_KILL_AT");
  }
  std::string log() const { return child_->log(); }
  double elapsedMs() const { return msSince(t0_); }
  // polls the log until `done(log)`; false when the child ended first or on time-out
  bool waitFor(const std::function<bool(const std::string&)>& done) {
    const auto give_up = Clock::now() + kRunTimeout;
    while (Clock::now() < give_up) {
      if (done(log())) return true;
      if (!child_->running()) return done(log());
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }
  // sleeps `ms` unless the child ends first; false when it ended
  bool sleepWhileRunning(double ms) {
    return child_->sleepWhileRunning(ms, std::chrono::milliseconds(1));
  }
  void kill() const { child_->killNow(); }
  std::optional<int> exitCode() {
    return child_->waitExit(std::chrono::duration_cast<std::chrono::milliseconds>(kRunTimeout));
  }

 private:
  Clock::time_point t0_;
  std::unique_ptr<ChildProcess> child_;
};

// What a crash must never do to the project (integrity, one run, no session twice or lost).
void expectProjectIntact(const fs::path& out, const std::map<int, int>& reference_transitions,
                         const std::string& when) {
  const auto problems = fes::testing::projectProblems(out / "fescycle.db", reference_transitions);
  EXPECT_TRUE(problems.empty()) << when << ": " << fes::testing::joined(problems);
}

// Where a kill landed, from the project: the stage it did not complete, or "write" when
// every stage is done and DIR's output set is not complete; "none" when the run was done.
std::string landedIn(const fs::path& out) {
  auto p = fes::project::RiderProject::open((out / "fescycle.db").string());
  if (!p) return "unreadable: " + p.error();
  const auto run = p->currentRun();
  if (!run || !run.value()) return "no run";
  const auto next = fes::project::nextStage(p.value(), *run.value());
  if (!next) return "unreadable: " + next.error();
  if (next->stage == fes::project::StageId::done) {
    return fes::pipeline::outputsComplete(out.string(), *run.value()) ? "none" : "write";
  }
  std::string stage = fes::project::toString(next->stage);
  if (next->stage == fes::project::StageId::session) {
    stage += " " + std::to_string(next->session_ordinal);
  }
  return stage;
}

// The position of a phase (or of where the run stands) in phaseOrder(); the stages before
// the model count as the model's.
std::size_t positionOf(const std::string& phase) {
  const auto order = phaseOrder();
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (order[k] == phase) return k;
  }
  return phase == "none" ? order.size() : 0;
}

// the phase group a stage counts in: training, session (1..10), finetuning, evaluation,
// write (the report files), or model
std::string groupOf(const std::string& landed) {
  return landed.rfind("session", 0) == 0 ? "session" : landed;
}

// Files in DIR (relative paths) but the project database and its WAL files.
std::set<std::string> outputFiles(const fs::path& out) {
  std::set<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), out).string();
    if (rel.rfind("fescycle.db", 0) == 0) continue;
    files.insert(rel);
  }
  return files;
}

// Staging folders and half-written files left beside or in DIR.
std::vector<std::string> leftovers(const fs::path& out) {
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    const std::string name = e.path().filename().string();
    if (name.find("." + out.filename().string() + ".partial") == 0) found.push_back(name);
  }
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (name.find(".partial") != std::string::npos || name.ends_with(".tmp")) {
      found.push_back(e.path().string());
    }
  }
  return found;
}

nlohmann::json reportWithoutTimings(const fs::path& out) {
  auto j = nlohmann::json::parse(fes::testing::slurp(out / "report.json"));
  j.erase("timings_s");
  j["finetune"].erase("wall_s");
  return j;
}

struct Kill {
  std::string aimed, how, landed;
  double after_begin_ms = -1.0, at_ms = 0.0;
};

TEST(CrashCampaign, TwentyKillsAcrossEveryPhaseLoseNothingAndDuplicateNothing) {
  const auto campaign_t0 = Clock::now();
  std::mt19937 random(kCampaignSeed);
  std::printf("crash campaign: seed %u\n", kCampaignSeed);

  // the uninterrupted run of the same seed, timed phase by phase from its log
  const fs::path whole = scratch("uninterrupted");
  fs::remove_all(whole);
  std::map<std::string, double> finished_at_ms;
  {
    FescycleRun r(whole, "");
    const auto order = phaseOrder();
    ASSERT_TRUE(r.waitFor([&](const std::string& log) {
      for (const auto& phase : order) {
        if (!finished_at_ms.count(phase) && phase != "write" && finished(log, phase)) {
          finished_at_ms[phase] = r.elapsedMs();
        }
      }
      return log.find("report: ") != std::string::npos;
    })) << r.log();
    finished_at_ms["write"] = r.elapsedMs();
    ASSERT_EQ(r.exitCode(), 0) << r.log();
  }
  std::map<std::string, double> length_ms;
  for (const auto& phase : phaseOrder()) {
    if (phase == "model") continue;
    ASSERT_TRUE(finished_at_ms.count(phase) && finished_at_ms.count(before(phase))) << phase;
    length_ms[phase] = finished_at_ms[phase] - finished_at_ms[before(phase)];
  }
  std::printf(
      "uninterrupted run: %.0f ms; training %.0f ms, a session ~%.0f ms, fine-tuning %.0f ms, "
      "evaluation %.0f ms, report files %.0f ms\n",
      finished_at_ms["write"], length_ms["training"], length_ms["session 5"],
      length_ms["finetuning"], length_ms["evaluation"], length_ms["write"]);
  std::map<int, int> reference_transitions;
  {
    fes::testing::ProjectSql db(whole / "fescycle.db");
    reference_transitions = db.transitionsPerSession(1);
    ASSERT_EQ(reference_transitions.size(), 10u);
  }

  // DIR as an older fescycle left it (no manifest): its own file names that this run does
  // not write, and the user's own files, which must survive
  const fs::path out = scratch("campaign");
  fs::remove_all(out);
  fs::create_directories(out / "patterns");
  fs::create_directories(out / "plots");
  fs::create_directories(out / "recordings");
  const std::map<std::string, std::string> stale = {
      {"patterns/emg.json", "{\"name\": \"an old EMG-based pattern\"}\n"},
      {"plots/learning_curve.png", "old png"},
      {"recordings/evaluation_emg.csv", "old evaluation\n"},
      {"report.json", "{\"an old report\": true}\n"}};
  const std::map<std::string, std::string> users = {{"notes.txt", "the therapist's notes\n"},
                                                    {"patterns/my_pattern.json", "{\"mine\": 1}\n"},
                                                    {"plots/photo.png", "not ours"}};
  for (const auto& [rel, text] : stale) std::ofstream(out / rel) << text;
  for (const auto& [rel, text] : users) std::ofstream(out / rel) << text;
  // a staging folder of a fescycle killed long ago (no such process)
  fs::create_directories(out.parent_path() / ("." + out.filename().string() + ".partial-999999"));

  std::vector<Kill> kills;
  std::map<std::string, int> per_phase;
  bool complete = false;
  const auto note = [&](Kill k) {
    k.landed = landedIn(out);
    kills.push_back(k);
    const std::string group = k.how.rfind("hook commit", 0) == 0 ? "commit" : groupOf(k.landed);
    ++per_phase[group];
    std::printf("kill %2zu: %-26s aimed at %-10s at %6.0f ms of the run", kills.size(),
                k.how.c_str(), k.aimed.c_str(), k.at_ms);
    if (k.after_begin_ms >= 0) std::printf(" (%4.0f ms into it)", k.after_begin_ms);
    std::printf(" -> hit %s\n", k.landed.c_str());
    std::fflush(stdout);
    expectProjectIntact(out, reference_transitions, "after kill " + std::to_string(kills.size()));
  };
  // a kill from outside at a random part [lo, hi) of `phase`, once the child has begun it
  // a phase the run is already past (an earlier kill landed late) is not aimed at again
  const auto past = [&](const std::string& phase) {
    if (!fs::exists(out / "fescycle.db")) return false;
    const std::string now = landedIn(out);
    if (positionOf(now) <= positionOf(phase)) return false;
    std::printf("aimed at %s: the run is past it (at %s), skipped\n", phase.c_str(), now.c_str());
    return true;
  };
  const auto killDuring = [&](const std::string& phase, double lo, double hi) {
    if (complete || past(phase)) return;
    FescycleRun r(out, "");
    Kill k;
    k.aimed = phase;
    k.how = "SIGKILL from outside";
    ASSERT_TRUE(r.waitFor([&](const std::string& log) { return begun(log, phase); }))
        << phase << " never began:\n"
        << r.log();
    // The phase lengths come from the reference run, which CI measures while other tests
    // load the machine; a later run may be ~3x faster and finish the phase (or the whole
    // run) before a kill aimed by the reference lands. So aim within the first third.
    constexpr double kFasterLaterRuns = 0.35;
    const double wait_ms = std::uniform_real_distribution<double>(lo, hi)(random) *
                           kFasterLaterRuns * length_ms.at(phase);
    const double begin_ms = r.elapsedMs();
    if (!r.sleepWhileRunning(wait_ms)) {
      complete = true;  // it finished first: this run is the one that ended complete
      ASSERT_EQ(r.exitCode(), 0) << r.log();
      std::printf("aimed at %s %.0f ms in: the run completed first\n", phase.c_str(), wait_ms);
      return;
    }
    r.kill();
    k.at_ms = r.elapsedMs();
    k.after_begin_ms = k.at_ms - begin_ms;
    const auto code = r.exitCode();
    ASSERT_TRUE(code.has_value());
    if (*code == 0) {
      complete = true;
      return;
    }
    EXPECT_EQ(*code, 128 + SIGKILL) << r.log();
    note(k);
  };
  // the test hook's kill at a deterministic point
  const auto killAt = [&](const std::string& point, const std::string& aimed) {
    if (complete || past(aimed)) return;
    FescycleRun r(out, point);
    const auto code = r.exitCode();
    ASSERT_TRUE(code.has_value());
    ASSERT_EQ(*code, 128 + SIGKILL) << point << ":\n" << r.log();
    ASSERT_NE(r.log().find("FESCYCLE_TEST_KILL_AT: killed at"), std::string::npos) << r.log();
    Kill k;
    k.aimed = aimed;
    k.how = "hook " + point;
    k.at_ms = r.elapsedMs();
    note(k);
  };
  const auto nextSession = [&] {
    const std::string landed = landedIn(out);
    return landed.rfind("session ", 0) == 0 ? std::stoi(landed.substr(8)) : 1;
  };

  // training: killed from outside five times (each rerun trains again from the start),
  // then inside its commit
  for (int k = 0; k < 5; ++k) killDuring("training", 0.05, 0.6);
  killAt("commit:training", "training");
  // sessions: chained, each kill at a later session (a rerun rides the killed one again)
  killDuring("session 1", 0.1, 0.8);
  for (int k = 0; k < 5 && !complete; ++k) {
    const int target =
        std::min(10, nextSession() + std::uniform_int_distribution<int>(0, 1)(random));
    killDuring("session " + std::to_string(target), 0.1, 0.8);
  }
  killAt("commit:session:" + std::to_string(nextSession()),
         "session " + std::to_string(nextSession()));
  // fine-tuning: from outside four times, then inside its commit
  killDuring("finetuning", 0.05, 0.6);
  for (int k = 0; k < 3; ++k) killDuring("finetuning", 0.05, 0.6);
  killAt("commit:finetuning", "finetuning");
  // evaluation
  for (int k = 0; k < 2; ++k) killDuring("evaluation", 0.05, 0.6);
  killAt("commit:evaluation", "evaluation");
  // the report files: between steps of moving them into DIR, then from outside
  for (const int step : {2, 3, 17}) killAt("outputs:" + std::to_string(step), "write");
  for (int k = 0; k < 3; ++k) killDuring("write", 0.02, 0.5);

  // the same command once more: it ends complete
  if (!complete) {
    FescycleRun last(out, "");
    ASSERT_EQ(last.exitCode(), 0) << last.log();
    EXPECT_NE(last.log().find("writing them again"), std::string::npos) << last.log();
  }
  const double wall_s = msSince(campaign_t0) / 1000.0;

  // ---- the project: as if never interrupted ----
  expectProjectIntact(out, reference_transitions, "at the end");
  EXPECT_EQ(landedIn(out), "none") << "the run and its output set are complete";
  {
    fes::testing::ProjectSql db(out / "fescycle.db");
    const auto stages = db.rows(
        "SELECT stage, session_ordinal, count(*) FROM stage_completions WHERE "
        "pipeline_run_id = 1 GROUP BY stage, session_ordinal");
    EXPECT_EQ(stages.size(), 5u + 10u) << "measure, model, training, 10 sessions, fine-tuning, "
                                          "evaluation: each once";
    EXPECT_EQ(db.one("SELECT count(*) FROM sessions WHERE pipeline_run_id = 1 AND kind = "
                     "'adjustment'"),
              "10");
    EXPECT_EQ(db.one("SELECT count(*) FROM training_runs WHERE pipeline_run_id = 1"), "2")
        << "one SAC training, one fine-tuning";
    // the fine-tuning says what it learned from: exactly the ten stored sessions' transitions
    int stored_transitions = 0;
    for (const auto& [ordinal, n] : db.transitionsPerSession(1)) stored_transitions += n;
    const std::string summary = db.one(
        "SELECT summary FROM stage_completions WHERE pipeline_run_id = 1 AND stage = "
        "'finetuning'");
    EXPECT_NE(summary.find(" on " + std::to_string(stored_transitions) + " transitions"),
              std::string::npos)
        << summary;
    EXPECT_EQ(db.one("SELECT count(*) FROM transitions t JOIN sessions s ON s.id = "
                     "t.session_id WHERE s.pipeline_run_id = 1 AND s.kind = 'adjustment'"),
              std::to_string(stored_transitions));
  }
  {
    auto mine = fes::project::RiderProject::open((out / "fescycle.db").string());
    auto theirs = fes::project::RiderProject::open((whole / "fescycle.db").string());
    ASSERT_TRUE(mine && theirs);
    const auto a = fes::project::loadRunResult(mine.value(), 1);
    const auto b = fes::project::loadRunResult(theirs.value(), 1);
    ASSERT_TRUE(a && b);
    ASSERT_EQ(a->sessions.size(), 10u);
    ASSERT_EQ(a->evaluations.size(), 2u);
    // sessions, transitions, the model-based and fine-tuned patterns, the agents: to the bit
    fes::testing::expectSameResultToTheBit(a.value(), b.value());
    EXPECT_EQ(a->transitions.size(), b->transitions.size());
  }

  // ---- DIR: the uninterrupted run's output set, nothing stale, nothing half-written ----
  EXPECT_TRUE(leftovers(out).empty()) << leftovers(out).front();
  std::set<std::string> expected = outputFiles(whole);
  for (const auto& [rel, text] : users) expected.insert(rel);
  EXPECT_EQ(outputFiles(out), expected);
  for (const auto& [rel, text] : stale) {
    if (rel != "report.json") {
      EXPECT_FALSE(fs::exists(out / rel)) << rel << " is stale";
    }
  }
  for (const auto& [rel, text] : users) {
    EXPECT_EQ(fes::testing::slurp(out / rel), text) << rel << " is the user's";
  }
  int compared = 0;
  for (const auto& rel : outputFiles(whole)) {
    if (rel == "report.json" || rel == fes::pipeline::kOutputManifest) continue;
    EXPECT_EQ(fes::testing::slurp(out / rel), fes::testing::slurp(whole / rel)) << rel;
    ++compared;
  }
  EXPECT_EQ(compared, 2 + 10 + 10 + 2 + 4);  // patterns, session patterns, recordings, plots
  EXPECT_EQ(reportWithoutTimings(out), reportWithoutTimings(whole));
  // every file report.json names is there, and the manifest names exactly the set
  const auto report = nlohmann::json::parse(fes::testing::slurp(out / "report.json"));
  for (const auto& [role, rel] : report.at("files").items()) {
    EXPECT_TRUE(fs::exists(out / rel.get<std::string>())) << role;
  }
  const auto manifest =
      nlohmann::json::parse(fes::testing::slurp(out / fes::pipeline::kOutputManifest));
  EXPECT_EQ(manifest.at("complete"), true);
  std::set<std::string> listed;
  for (const auto& f : manifest.at("files")) listed.insert(f.get<std::string>());
  std::set<std::string> ours = outputFiles(out);
  for (const auto& [rel, text] : users) ours.erase(rel);
  ours.erase(fes::pipeline::kOutputManifest);
  EXPECT_EQ(listed, ours);

  // ---- the campaign ----
  std::printf("crash campaign: %zu kills survived (", kills.size());
  for (const auto& [phase, n] : per_phase) std::printf(" %s %d", phase.c_str(), n);
  std::printf(" ); total wall time %.1f s (goal <= 90 s)\n", wall_s);
  std::fflush(stdout);
  EXPECT_GE(kills.size(), 20u);
  for (const char* phase : {"training", "session", "finetuning", "write", "commit"}) {
    EXPECT_GE(per_phase[phase], 3) << phase;
  }
}

}  // namespace
