// `fescycle --headless --out DIR` resumes DIR/fescycle.db after a crash: the process is
// killed (SIGKILL, FESCYCLE_TEST_KILL_AT, engine/project/test_kill_hook.h) during training
// or in the middle of session 4, and the same command run again continues from the last
// completed stage -- training done once, sessions 1-3 untouched, session 4 ridden once --
// and ends with patterns and recordings byte-identical to an uninterrupted run. An unfinished
// run is not continued with other settings (exit 2, nothing written). Reduced budget: one
// learner, 10 episodes, 10 CQL steps, 5-s evaluations (a few seconds per run).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "../support/cli_run.h"
#include "store/store.h"

namespace {

namespace fs = std::filesystem;
using fes::testing::CliRun;

fs::path scratch(const std::string& name) {
  return fes::testing::scratchPath("fescycle_headless_resume", name);
}

const std::string kBudget =
    "--headless --seed 1 --beta 0.1 --learners 1 --max-episodes 10 --finetune-steps 10 "
    "--evaluation-seconds 5 --no-png";

CliRun run(const fs::path& out, const std::string& kill_at = "", const std::string& extra = "") {
  if (kill_at.empty()) {
    ::unsetenv("FESCYCLE_TEST_KILL_AT");
  } else {
    ::setenv("FESCYCLE_TEST_KILL_AT", kill_at.c_str(), 1);
  }
  CliRun r = fes::testing::runFescycle(kBudget + extra + " --out " + out.string(),
                                       out.parent_path() / (out.filename().string() + "_io"));
  ::unsetenv("FESCYCLE_TEST_KILL_AT");
  return r;
}

fes::store::Store openDb(const fs::path& out) {
  auto db = fes::store::Store::open((out / "fescycle.db").string());
  EXPECT_TRUE(db) << db.error();
  return std::move(db).value();
}

int completions(const fes::store::Store& db, const std::string& stage, int ordinal = 0) {
  int n = 0;
  const auto all = db.stageCompletions(1);
  for (const auto& c : all.value()) {
    n += c.record.stage == stage && c.record.session_ordinal == ordinal ? 1 : 0;
  }
  return n;
}

nlohmann::json reportWithoutTimings(const fs::path& out) {
  auto j = nlohmann::json::parse(fes::testing::slurp(out / "report.json"));
  j.erase("timings_s");
  j["finetune"].erase("wall_s");
  return j;
}

TEST(HeadlessResume, KilledDuringTrainingTheRerunTrainsOnceAndCompletes) {
  const fs::path out = scratch("killed_in_training");
  fs::remove_all(out);
  const CliRun killed = run(out, "training:5");
  EXPECT_NE(killed.exit_code, 0);
  EXPECT_NE(killed.err.find("killed at training episode 5"), std::string::npos) << killed.err;
  {
    fes::store::Store db = openDb(out);
    EXPECT_EQ(db.countRows("training_runs").value(), 0) << "nothing of the killed training";
    EXPECT_EQ(completions(db, "model"), 1);
  }
  EXPECT_FALSE(fs::exists(out / "report.json"));
  const CliRun again = run(out);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("resuming run 1"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("completed stages (skipped): measure, model; next: training"),
            std::string::npos)
      << again.err;
  fes::store::Store db = openDb(out);
  EXPECT_EQ(db.countRows("pipeline_runs").value(), 1);
  EXPECT_EQ(completions(db, "training"), 1);
  EXPECT_EQ(db.trainingRunIds(1, fes::store::TrainingKind::sac).value().size(), 1u);
  EXPECT_EQ(completions(db, "evaluation"), 1);
  EXPECT_TRUE(fs::exists(out / "report.json"));
}

TEST(HeadlessResume, KilledInSession4TheRerunRidesOnAsIfNeverStopped) {
  const fs::path whole = scratch("uninterrupted");
  const fs::path out = scratch("killed_in_session_4");
  fs::remove_all(whole);
  fs::remove_all(out);
  const CliRun reference = run(whole);
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  const CliRun killed = run(out, "session:4:100");
  EXPECT_NE(killed.exit_code, 0);
  EXPECT_NE(killed.err.find("killed at session 4 sample 100"), std::string::npos) << killed.err;
  std::vector<fes::store::StoredSession> before;
  {
    fes::store::Store db = openDb(out);
    const auto ids = db.sessionIds(1).value();
    ASSERT_EQ(ids.size(), 3u) << "sessions 1-3 committed, nothing of session 4";
    for (const auto id : ids) before.push_back(db.loadSession(id).value());
    EXPECT_EQ(completions(db, "session", 4), 0);
  }
  // the unfinished run is not continued with other settings
  const CliRun other = run(out, "", " --cql-weight 1");
  EXPECT_EQ(other.exit_code, 2) << other.err;
  EXPECT_NE(other.err.find("cql_weight: 2.0 in the project, 1.0 given"), std::string::npos)
      << other.err;
  EXPECT_EQ(openDb(out).countRows("pipeline_runs").value(), 1) << "nothing written";

  const CliRun again = run(out);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("completed stages (skipped): measure, model, training, sessions 1-3; "
                           "next: session 4"),
            std::string::npos)
      << again.err;
  fes::store::Store db = openDb(out);
  EXPECT_EQ(completions(db, "training"), 1);
  EXPECT_EQ(completions(db, "session", 4), 1) << "session 4 ridden once";
  const auto ids = db.sessionIds(1).value();
  ASSERT_EQ(ids.size(), 10u + 2u + 6u);  // ten sessions, two evaluations, six start-check rides
  for (std::size_t k = 0; k < before.size(); ++k) {
    const auto now = db.loadSession(ids[k]).value();
    EXPECT_EQ(now.id, before[k].id);
    EXPECT_EQ(now.created_at, before[k].created_at);
    EXPECT_EQ(now.record.ordinal, static_cast<int>(k) + 1);
  }
  // the same files as the uninterrupted run, byte for byte
  int compared = 0;
  for (const char* folder : {"patterns", "recordings"}) {
    for (const auto& f : fs::directory_iterator(whole / folder)) {
      const fs::path mine = out / folder / f.path().filename();
      ASSERT_TRUE(fs::exists(mine)) << mine;
      EXPECT_EQ(fes::testing::slurp(mine), fes::testing::slurp(f.path())) << mine;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 2 + 10 + 10 + 2);  // model-based, fine-tuned; 10 + 10 sessions; 2 evaluations
  EXPECT_EQ(reportWithoutTimings(out), reportWithoutTimings(whole));
}

TEST(HeadlessResume, AFinishedRunIsKeptAndTheSameCommandAddsASecond) {
  const fs::path out = scratch("history");
  fs::remove_all(out);
  ASSERT_EQ(run(out).exit_code, 0);
  const std::string first_report = fes::testing::slurp(out / "report.json");
  const CliRun second = run(out, "", " --seed 2");
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_NE(second.err.find("new run 2"), std::string::npos) << second.err;
  fes::store::Store db = openDb(out);
  EXPECT_EQ(db.countRows("pipeline_runs").value(), 2);
  EXPECT_EQ(db.sessionIds(1).value().size(), 18u) << "the first run's sessions are kept";
  EXPECT_EQ(db.sessionIds(2).value().size(), 18u);
  EXPECT_NE(fes::testing::slurp(out / "report.json"), first_report) << "the report is run 2's";
}

}  // namespace
