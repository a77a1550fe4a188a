// The method as resumable stages over a rider project (engine/project/): every stage in
// order -- with a cancelled session attempt, a closed and reopened project and a new rig
// object in the middle -- gives, read back with loadRunResult, the same result as
// runPipeline to the bit; nextStage walks measure -> model -> training -> sessions ->
// finetuning -> evaluation -> done; a finished stage is refused; a cancelled stage commits
// nothing; a second run accumulates beside the first. Reduced budget: 10 SAC episodes of
// one learner, 4 sessions, 10 CQL steps, 5-s evaluations.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "../support/pipeline_result_bits.h"
#include "../support/reduced_method.h"
#include "../support/shipped_resources.h"
#include "pipeline/report.h"
#include "project/run_settings_json.h"
#include "project/stages.h"
#include "virtual_rig/virtual_rig.h"

namespace {

using namespace fes;
using fes::testing::sameBits;
namespace fs = std::filesystem;
using project::NextStage;
using project::StageId;

// 4 sessions, and the shipped pattern evaluated as EMG-based too
pipeline::PipelineOptions reducedOptions() {
  return fes::testing::reducedPipelineOptions({.sessions = 4, .emg_pattern = true});
}

project::RunSettings reducedSettings() {
  project::RunSettings s;
  s.options = reducedOptions();
  s.rig_spec = "fatigable";  // fatigue carries across sessions: the rig state matters
  s.label = "test";
  return s;
}

std::unique_ptr<devices::VirtualRig> newRig() {
  auto rig =
      devices::VirtualRig::create(fes::testing::shippedDefaultSetup(), "fatigable", {},
                                  devices::limitsFromSettings({}, "default settings").value());
  EXPECT_TRUE(rig) << rig.error();
  return std::move(rig).value();
}

std::string projectPath(const std::string& folder, const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("fes_rider_project_" + std::to_string(::getpid())) / folder;
  fs::create_directories(dir);
  fs::remove(dir / name);
  return (dir / name).string();
}

// The report of a result, without its wall-clock timings: every number the method computed.
nlohmann::json reportOf(const pipeline::PipelineResult& r) {
  pipeline::ReportContext c;
  c.setup = fes::testing::shippedDefaultSetup();
  c.options = reducedOptions();
  auto j = nlohmann::json::parse(pipeline::reportJson(r, c));
  j.erase("timings_s");
  j["finetune"].erase("wall_s");
  return j;
}

// SQL on the project file through a connection of its own (as another program would)
void rawExecute(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message), SQLITE_OK)
      << (message ? message : "");
  sqlite3_free(message);
  sqlite3_close(db);
}

std::int64_t rowsOfRun(const store::Store& db) {
  std::int64_t n = 0;
  for (const char* table : {"patterns", "sessions", "session_samples", "transitions",
                            "rig_snapshots", "stage_completions"}) {
    n += db.countRows(table).value();
  }
  return n;
}

// One project taken through every stage, the way a user with interruptions would.
class RiderProjectStages : public ::testing::Test {
 protected:
  // The shared run is built in the first test's SetUp, not in SetUpTestSuite: GoogleTest
  // skips every test of a suite whose SetUpTestSuite fails and CTest counts those skips as
  // passes, so a broken build of the run went unseen; a failing SetUp fails its test.
  void SetUp() override {
    if (state_ == nullptr) build();
    ASSERT_TRUE(state_->complete) << "the shared run did not build (the first test says why)";
  }
  static void build() {
    state_ = new State;
    State& s = *state_;
    // the reference: the whole method in one call
    {
      auto model = CyclingModel::build(fes::testing::shippedDefaultSetup());
      ASSERT_TRUE(model) << model.error();
      auto rig = newRig();
      auto reference = pipeline::runPipeline(model.value(), *rig, reducedOptions());
      ASSERT_TRUE(reference) << reference.error();
      s.reference = std::move(reference).value();
    }
    s.path = projectPath("stages", "rider.fescycle");
    auto created = project::RiderProject::create(s.path, "Ann");
    ASSERT_TRUE(created) << created.error();
    auto p = std::make_unique<project::RiderProject>(std::move(created).value());
    auto run = project::measureStage(*p, fes::testing::shippedDefaultSetup(), reducedSettings());
    ASSERT_TRUE(run) << run.error();
    s.run = run.value();
    auto rig = newRig();
    project::StageContext context;
    auto record = [&]() {
      auto next = project::nextStage(*p, s.run);
      ASSERT_TRUE(next) << next.error();
      s.sequence.push_back(next.value());
    };
    record();
    ASSERT_TRUE(project::modelStage(*p, s.run));
    record();
    ASSERT_TRUE(project::trainingStage(*p, s.run, context));
    record();
    ASSERT_TRUE(project::sessionStage(*p, s.run, *rig, context));
    record();
    // session 2: a first attempt cancelled half-way commits nothing
    {
      std::atomic<bool> cancel{false};
      project::StageContext cancelling;
      cancelling.cancel = &cancel;
      int samples = 0;
      cancelling.ride = [&](double, double, double) {
        if (++samples == 200) cancel = true;
      };
      s.rows_before_cancel = p->store().countRows("session_samples").value();
      auto outcome = project::sessionStage(*p, s.run, *rig, cancelling);
      ASSERT_TRUE(outcome) << outcome.error();
      s.cancelled_outcome = outcome.value();
      s.rows_after_cancel = p->store().countRows("session_samples").value();
      record();
    }
    ASSERT_TRUE(project::sessionStage(*p, s.run, *rig, context));
    record();
    // the window closes: project and rig gone; reopened, a new rig object rides on
    p.reset();
    rig.reset();
    auto reopened = project::RiderProject::open(s.path);
    ASSERT_TRUE(reopened) << reopened.error();
    p = std::make_unique<project::RiderProject>(std::move(reopened).value());
    rig = newRig();
    // session 3: a first attempt whose last write fails (a trigger refuses the rig
    // snapshot, after the session, its samples and transitions were written) stores nothing
    {
      rawExecute(s.path,
                 "CREATE TRIGGER refuse BEFORE INSERT ON rig_snapshots "
                 "BEGIN SELECT RAISE(ABORT, 'refused by the test'); END;");
      s.rows_before_failure = rowsOfRun(p->store());
      auto failed = project::sessionStage(*p, s.run, *rig, context);
      ASSERT_FALSE(failed);
      s.failure = failed.error();
      s.rows_after_failure = rowsOfRun(p->store());
      rawExecute(s.path, "DROP TRIGGER refuse;");
      record();
    }
    for (int k = 3; k <= 4; ++k) {
      auto outcome = project::sessionStage(*p, s.run, *rig, context);
      ASSERT_TRUE(outcome) << outcome.error();
      s.session_summaries.push_back(outcome->summary);
      record();
    }
    s.refused_session = project::sessionStage(*p, s.run, *rig, context).error();
    ASSERT_TRUE(project::fineTuneStage(*p, s.run, context));
    record();
    ASSERT_TRUE(project::evaluationStage(*p, s.run, *rig, context));
    record();
    s.refused_model = project::modelStage(*p, s.run).error();
    auto loaded = project::loadRunResult(*p, s.run);
    ASSERT_TRUE(loaded) << loaded.error();
    s.loaded = std::move(loaded).value();
    s.project = std::move(p);
    s.complete = true;
  }
  static void TearDownTestSuite() { delete state_; }

  struct State {
    pipeline::PipelineResult reference, loaded;
    std::string path;
    store::RowId run = 0;
    std::vector<NextStage> sequence;
    project::StageOutcome cancelled_outcome;
    std::int64_t rows_before_cancel = 0, rows_after_cancel = 0;
    std::int64_t rows_before_failure = 0, rows_after_failure = 0;
    std::string failure;
    std::vector<std::string> session_summaries;
    std::string refused_session, refused_model;
    std::unique_ptr<project::RiderProject> project;
    bool complete = false;  // build() ran to its end
  };
  static State* state_;
};
RiderProjectStages::State* RiderProjectStages::state_ = nullptr;

TEST_F(RiderProjectStages, NextStageWalksTheMethodInOrder) {
  ASSERT_TRUE(state_->project);
  const std::vector<NextStage> expected = {
      {StageId::model, 0},      {StageId::training, 0}, {StageId::session, 1},
      {StageId::session, 2},    {StageId::session, 2},  {StageId::session, 3},
      {StageId::session, 3},    {StageId::session, 4},  {StageId::finetuning, 0},
      {StageId::evaluation, 0}, {StageId::done, 0}};
  ASSERT_EQ(state_->sequence.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(state_->sequence[i], expected[i])
        << i << ": " << project::toString(state_->sequence[i].stage) << " "
        << state_->sequence[i].session_ordinal;
  }
  EXPECT_NE(state_->session_summaries.front().find("session 3: "), std::string::npos)
      << state_->session_summaries.front();
  EXPECT_NE(state_->session_summaries.front().find(" RPM"), std::string::npos);
}

TEST_F(RiderProjectStages, ACancelledSessionCommitsNothing) {
  ASSERT_TRUE(state_->project);
  EXPECT_TRUE(state_->cancelled_outcome.cancelled);
  EXPECT_EQ(state_->cancelled_outcome.next, (NextStage{StageId::session, 2}));
  EXPECT_EQ(state_->rows_after_cancel, state_->rows_before_cancel);
}

TEST_F(RiderProjectStages, AStageFailingAtItsLastWriteCommitsNothing) {
  ASSERT_TRUE(state_->project);
  EXPECT_NE(state_->failure.find("refused by the test"), std::string::npos) << state_->failure;
  EXPECT_NE(state_->failure.find("rig snapshot"), std::string::npos) << state_->failure;
  EXPECT_EQ(state_->rows_after_failure, state_->rows_before_failure);
}

TEST_F(RiderProjectStages, AFinishedStageIsRefused) {
  ASSERT_TRUE(state_->project);
  EXPECT_NE(state_->refused_session.find("never"), std::string::npos) << state_->refused_session;
  EXPECT_NE(state_->refused_session.find("finetuning"), std::string::npos)
      << state_->refused_session;
  EXPECT_NE(state_->refused_model.find("not model"), std::string::npos) << state_->refused_model;
  const store::Store& db = state_->project->store();
  EXPECT_EQ(db.countRows("stage_completions").value(), 1 + 1 + 1 + 4 + 1 + 1);
  // four sessions, three evaluations, six start-check rides (the rig's state after the last)
  EXPECT_EQ(db.countRows("sessions").value(), 4 + 3 + 6);
  EXPECT_EQ(db.countRows("rig_snapshots").value(), 4 + 3 + 1);
}

TEST_F(RiderProjectStages, LoadRunResultEqualsRunPipelineToTheBit) {
  ASSERT_TRUE(state_->project);
  const pipeline::PipelineResult& a = state_->reference;
  const pipeline::PipelineResult& b = state_->loaded;
  ASSERT_EQ(a.sessions.size(), 4u);
  ASSERT_EQ(b.sessions.size(), 4u);
  ASSERT_EQ(a.evaluations.size(), 3u);
  ASSERT_EQ(b.evaluations.size(), 3u);
  fes::testing::expectSameResultToTheBit(a, b);
  // and so every number of the report (all but wall-clock timings)
  EXPECT_EQ(reportOf(a), reportOf(b));
}

TEST_F(RiderProjectStages, ASecondRunAccumulatesBesideTheFirst) {
  ASSERT_TRUE(state_->project);
  project::RiderProject& p = *state_->project;
  const std::int64_t sessions = p.store().countRows("sessions").value();
  project::RunSettings other = reducedSettings();
  other.options.seed = 2;
  auto second = project::measureStage(p, fes::testing::shippedDefaultSetup(), other);
  ASSERT_TRUE(second) << second.error();
  EXPECT_NE(second.value(), state_->run);
  EXPECT_EQ(p.currentRun().value(), std::optional<store::RowId>(second.value()));
  EXPECT_EQ(project::nextStage(p, second.value()).value(), (NextStage{StageId::model, 0}));
  EXPECT_EQ(project::nextStage(p, state_->run).value(), (NextStage{StageId::done, 0}));
  EXPECT_EQ(p.store().countRows("sessions").value(), sessions);
  EXPECT_EQ(p.runSettings(second.value()).value().options.seed, 2u);
  EXPECT_EQ(project::firstSettingDifference(p.runSettings(state_->run).value(), other),
            "seed: 1 in the project, 2 given");
  const auto summary = p.summary();
  ASSERT_TRUE(summary) << summary.error();
  EXPECT_EQ(summary->rider_name, "Ann");
  EXPECT_EQ(summary->runs, 2);
  EXPECT_EQ(summary->next, (NextStage{StageId::model, 0}));
  EXPECT_EQ(summary->sessions_done, 0);
  ASSERT_TRUE(p.addNote("therapist", "quadriceps window looks early", std::nullopt));
  EXPECT_EQ(p.store().notes().value().size(), 1u);
  // the first run reads back as before
  auto again = project::loadRunResult(p, state_->run);
  ASSERT_TRUE(again) << again.error();
  EXPECT_EQ(reportOf(again.value()), reportOf(state_->loaded));
  // and the project is listed in its folder
  const auto listed = project::listProjects(fs::path(state_->path).parent_path().string());
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].runs, 2);
}

TEST(RiderProject, RunSettingsRoundTripAndProjectFiles) {
  project::RunSettings s = reducedSettings();
  s.options.finetune_beta = 0.25;
  const auto back = project::runSettingsFromJson(project::runSettingsToJson(s), "test");
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(project::firstSettingDifference(s, back.value()), "");
  EXPECT_EQ(back->options.finetune_beta, std::optional<double>(0.25));
  EXPECT_EQ(back->options.emg_pattern, s.options.emg_pattern);
  const std::string path = projectPath("files", "Ann Smith.fescycle");
  EXPECT_FALSE(project::RiderProject::open(path));
  ASSERT_TRUE(project::RiderProject::create(path, "Ann Smith"));
  EXPECT_FALSE(project::RiderProject::create(path, "Ann Smith")) << "refuses an existing file";
  const std::string folder = fs::path(path).parent_path().string();
  EXPECT_EQ(fs::path(project::newProjectPath(folder, "Ann Smith")).filename(),
            "Ann_Smith.fescycle");
}

}  // namespace
