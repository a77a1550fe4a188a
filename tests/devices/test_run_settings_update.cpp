// RiderProject::updateRunSettings: a run's settings change until the stage that uses them
// has run. Allowed changes are stored and read back exactly (doubles to the bit, the seed
// column, the rider row of a new rig); a change of a field some completed stage used is
// refused with the field's name and why, and changes nothing; a run whose muscles, beta,
// seed, rig and stimulation were changed after it started (as the wizard's Learn and Rig
// pages do) gives the same results, to the bit, as a run started with those settings.
// Reduced budget: 20 SAC episodes of one learner, 2 sessions, 100 CQL steps, 10-s
// evaluations.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "../support/pipeline_result_bits.h"
#include "../support/shipped_resources.h"
#include "pipeline/report.h"
#include "project/run_settings_json.h"
#include "project/stages.h"
#include "virtual_rig/virtual_rig.h"

namespace {

using namespace fes;
using fes::testing::sameBits;
namespace fs = std::filesystem;
using project::RunSettings;
using project::StageId;

// What a run starts with (the wizard's defaults at Measure), on the reduced budget.
RunSettings initialSettings() {
  RunSettings s;
  pipeline::PipelineOptions& o = s.options;
  o.seed = 1;
  o.muscles = 2;
  o.beta = 1.0;
  o.training.max_episodes = 20;
  o.training.learners = 1;
  o.plan.sessions = 2;
  o.finetune.gradient_steps = 100;
  o.evaluation_s = 10.0;
  s.rig_spec = "typical";
  s.label = "test";
  return s;
}

// What the Learn and Rig pages choose afterwards.
RunSettings chosenSettings() {
  RunSettings s = initialSettings();
  s.options.muscles = 3;
  s.options.beta = 0.1;  // a pattern that stimulates after only 20 episodes
  s.options.seed = 5;
  s.rig_spec = "1234";  // a random virtual cyclist from a seed
  s.options.stimulation.max_current_mA = {60, 70.5, 80, 61, 71.25, 81};
  s.options.stimulation.pulse_width_us = 250.0;
  s.options.stimulation.frequency_Hz = 30.0;
  return s;
}

std::string projectPath(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("fes_run_settings_update_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::remove(dir / name);
  return (dir / name).string();
}

// The rig the run's settings describe (as --headless and the wizard build it).
std::unique_ptr<devices::VirtualRig> rigOf(const RunSettings& s) {
  auto rig = devices::VirtualRig::create(
      fes::testing::shippedDefaultSetup(), s.rig_spec, s.options.stimulation,
      devices::limitsFromSettings(s.options.stimulation, "run settings").value());
  EXPECT_TRUE(rig) << rig.error();
  return std::move(rig).value();
}

// The riders row of a run: (spec, virtual_seed or -1), read with a connection of its own
std::pair<std::string, std::int64_t> riderOf(const std::string& path, store::RowId run) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* select = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db,
                               "SELECT r.spec, coalesce(r.virtual_seed, -1) FROM riders r "
                               "JOIN pipeline_runs p ON p.rider_id = r.id WHERE p.id = ?1",
                               -1, &select, nullptr),
            SQLITE_OK);
  sqlite3_bind_int64(select, 1, run);
  std::pair<std::string, std::int64_t> out{"?", -2};
  if (sqlite3_step(select) == SQLITE_ROW) {
    out.first = reinterpret_cast<const char*>(sqlite3_column_text(select, 0));
    out.second = sqlite3_column_int64(select, 1);
  }
  sqlite3_finalize(select);
  sqlite3_close(db);
  return out;
}

nlohmann::json reportOf(const pipeline::PipelineResult& r) {
  pipeline::ReportContext c;
  c.setup = fes::testing::shippedDefaultSetup();
  c.options = chosenSettings().options;
  auto j = nlohmann::json::parse(pipeline::reportJson(r, c));
  j.erase("timings_s");
  j["finetune"].erase("wall_s");
  return j;
}

TEST(RunSettingsUpdate, EverySettingIsFixedByAStage) {
  RunSettings s = initialSettings();
  s.base_pattern_id = 1;
  s.base_approval_id = 1;
  const auto run = nlohmann::json::parse(project::runSettingsToJson(s)).at("run");
  for (auto it = run.begin(); it != run.end(); ++it) {
    const StageId by = project::settingFixedBy(it.key());
    const bool at_start =
        it.key() == "format" || it.key() == "base_pattern_id" || it.key() == "base_approval_id";
    EXPECT_EQ(by == StageId::measure, at_start) << it.key();
  }
  EXPECT_EQ(project::settingFixedBy("muscles"), StageId::training);
  EXPECT_EQ(project::settingFixedBy("rig"), StageId::session);
  EXPECT_EQ(project::settingFixedBy("pulse_width_us"), StageId::session);
  EXPECT_EQ(project::settingFixedBy("cql_weight"), StageId::finetuning);
  EXPECT_EQ(project::settingFixedBy("evaluation_s"), StageId::evaluation);
  EXPECT_EQ(project::settingFixedBy("label"), StageId::done);
}

TEST(RunSettingsUpdate, AllowedChangesAreStoredAndReadBackExactly) {
  const std::string path = projectPath("allowed.fescycle");
  auto created = project::RiderProject::create(path, "Ann");
  ASSERT_TRUE(created) << created.error();
  project::RiderProject p = std::move(created).value();
  auto run = project::measureStage(p, fes::testing::shippedDefaultSetup(), initialSettings());
  ASSERT_TRUE(run) << run.error();
  ASSERT_TRUE(project::modelStage(p, run.value()));
  EXPECT_EQ(riderOf(path, run.value()), std::make_pair(std::string("typical"), std::int64_t{-1}));

  RunSettings changed = chosenSettings();
  changed.options.training.sac.actor_lr = 0.1 + 0.2;  // not a short decimal
  changed.options.finetune.cql.weight = 1.0 / 3.0;
  changed.options.evaluation_s = 12.5;
  changed.options.emg_pattern = fes::testing::shippedDefaultPattern();
  changed.label = "wizard";
  auto updated = p.updateRunSettings(run.value(), changed);
  ASSERT_TRUE(updated) << updated.error();
  EXPECT_TRUE(updated.value());
  auto back = p.runSettings(run.value());
  ASSERT_TRUE(back) << back.error();
  EXPECT_TRUE(project::settingDifferences(back.value(), changed).empty())
      << project::settingDifferences(back.value(), changed).front().text();
  EXPECT_TRUE(sameBits(back->options.training.sac.actor_lr, 0.1 + 0.2));
  EXPECT_TRUE(sameBits(back->options.finetune.cql.weight, 1.0 / 3.0));
  EXPECT_EQ(back->options.stimulation.max_current_mA, changed.options.stimulation.max_current_mA);
  EXPECT_EQ(back->label, "wizard");
  auto stored = p.store().loadPipelineRun(run.value());
  ASSERT_TRUE(stored) << stored.error();
  EXPECT_EQ(stored->record.seed, std::optional<std::int64_t>(5));
  EXPECT_EQ(riderOf(path, run.value()), std::make_pair(std::string("1234"), std::int64_t{1234}));
  // the same settings again: nothing to do
  auto again = p.updateRunSettings(run.value(), changed);
  ASSERT_TRUE(again) << again.error();
  EXPECT_FALSE(again.value());
  // invalid options are refused with their message, and nothing changes
  RunSettings invalid = changed;
  invalid.options.muscles = 4;
  auto refused = p.updateRunSettings(run.value(), invalid);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("muscles must be 2 or 3"), std::string::npos) << refused.error();
  // the approved base is the run's own, set when it starts
  RunSettings based = changed;
  based.base_pattern_id = 1;
  refused = p.updateRunSettings(run.value(), based);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("base_pattern_id cannot change any more"), std::string::npos)
      << refused.error();
  back = p.runSettings(run.value());
  ASSERT_TRUE(back) << back.error();
  EXPECT_TRUE(project::settingDifferences(back.value(), changed).empty());
  EXPECT_EQ(p.store().countRows("pipeline_runs").value(), 1);
  EXPECT_EQ(p.store().countRows("riders").value(), 1);
}

// Two projects: A started with the chosen settings; B started with the initial ones and
// changed as the wizard does (muscles, beta, seed after the model; rig and stimulation
// after training), with refused changes tried at every stage.
class RunSettingsUpdateStages : public ::testing::Test {
 protected:
  // The shared run is built in the first test's SetUp, not in SetUpTestSuite: GoogleTest
  // skips every test of a suite whose SetUpTestSuite fails and CTest counts those skips as
  // passes, so a broken build of the run went unseen; a failing SetUp fails its test.
  void SetUp() override {
    if (state_ == nullptr) build();
    ASSERT_TRUE(state_->done) << "the shared run did not build (the first test says why)";
  }
  static void build() {
    state_ = new State;
    State& s = *state_;
    const fes::Setup setup = fes::testing::shippedDefaultSetup();
    project::StageContext context;
    {
      auto created = project::RiderProject::create(projectPath("a.fescycle"), "A");
      ASSERT_TRUE(created) << created.error();
      project::RiderProject a = std::move(created).value();
      auto run = project::measureStage(a, setup, chosenSettings());
      ASSERT_TRUE(run) << run.error();
      auto rig = rigOf(chosenSettings());
      ASSERT_TRUE(project::modelStage(a, run.value()));
      for (auto next = project::nextStage(a, run.value()); next && next->stage != StageId::done;
           next = project::nextStage(a, run.value())) {
        auto outcome = project::runNextStage(a, run.value(), *rig, context);
        ASSERT_TRUE(outcome) << outcome.error();
      }
      auto loaded = project::loadRunResult(a, run.value());
      ASSERT_TRUE(loaded) << loaded.error();
      s.started = std::move(loaded).value();
    }
    auto created = project::RiderProject::create(projectPath("b.fescycle"), "B");
    ASSERT_TRUE(created) << created.error();
    project::RiderProject b = std::move(created).value();
    auto started = project::measureStage(b, setup, initialSettings());
    ASSERT_TRUE(started) << started.error();
    const store::RowId run = started.value();
    auto update = [&](auto&& change) -> std::string {
      auto now = b.runSettings(run);
      EXPECT_TRUE(now) << now.error();
      RunSettings next = now.value();
      change(next);
      auto updated = b.updateRunSettings(run, next);
      if (!updated) return updated.error();
      EXPECT_TRUE(updated.value());
      return {};
    };
    ASSERT_TRUE(project::modelStage(b, run));
    // the Learn page's choice, after the model
    ASSERT_EQ(update([](RunSettings& x) {
                x.options.muscles = 3;
                x.options.beta = 0.1;
                x.options.seed = 5;
              }),
              "");
    ASSERT_TRUE(project::trainingStage(b, run, context));
    s.after_training.push_back(update([](RunSettings& x) { x.options.muscles = 2; }));
    s.after_training.push_back(update([](RunSettings& x) { x.options.seed = 6; }));
    s.after_training.push_back(
        update([](RunSettings& x) { x.options.training.sac.actor_lr *= 2.0; }));
    // two fields: the first one fixed (in the stored order) is named
    s.after_training.push_back(update([](RunSettings& x) {
      x.options.finetune.gradient_steps = 50;
      x.options.beta = 0.2;
    }));
    // the Rig page's choice, after training and before session 1
    ASSERT_EQ(update([](RunSettings& x) {
                const RunSettings c = chosenSettings();
                x.rig_spec = c.rig_spec;
                x.options.stimulation = c.options.stimulation;
              }),
              "");
    const RunSettings rig_settings = b.runSettings(run).value();
    auto rig = rigOf(rig_settings);
    ASSERT_TRUE(project::sessionStage(b, run, *rig, context));
    s.after_session.push_back(update([](RunSettings& x) { x.rig_spec = "weak"; }));
    s.after_session.push_back(
        update([](RunSettings& x) { x.options.stimulation.max_current_mA[1] = 50.0; }));
    s.after_session.push_back(update([](RunSettings& x) { x.options.plan.sessions = 3; }));
    s.after_session.push_back(update([](RunSettings& x) { x.options.transitions.step_s *= 2; }));
    // fine-tuning and evaluation options still change (and back, to compare with A)
    s.allowed.push_back(update([](RunSettings& x) { x.options.finetune.gradient_steps = 70; }));
    s.allowed.push_back(update([](RunSettings& x) { x.options.finetune.gradient_steps = 100; }));
    ASSERT_TRUE(project::sessionStage(b, run, *rig, context));
    ASSERT_TRUE(project::fineTuneStage(b, run, context));
    s.after_finetuning.push_back(
        update([](RunSettings& x) { x.options.finetune.cql.weight *= 2.0; }));
    s.allowed.push_back(update([](RunSettings& x) { x.options.evaluation_s = 5.0; }));
    s.allowed.push_back(update([](RunSettings& x) { x.options.evaluation_s = 10.0; }));
    s.settings_before_evaluation = b.runSettings(run).value();
    ASSERT_TRUE(project::evaluationStage(b, run, *rig, context));
    s.after_evaluation.push_back(update([](RunSettings& x) { x.options.evaluation_s = 20.0; }));
    s.allowed.push_back(update([](RunSettings& x) { x.label = "renamed"; }));
    s.settings_after = b.runSettings(run).value();
    auto loaded = project::loadRunResult(b, run);
    ASSERT_TRUE(loaded) << loaded.error();
    s.updated = std::move(loaded).value();
    s.done = true;
  }
  static void TearDownTestSuite() { delete state_; }

  struct State {
    pipeline::PipelineResult started, updated;
    std::vector<std::string> after_training, after_session, after_finetuning, after_evaluation;
    std::vector<std::string> allowed;
    RunSettings settings_before_evaluation, settings_after;
    bool done = false;
  };
  static State* state_;
};
RunSettingsUpdateStages::State* RunSettingsUpdateStages::state_ = nullptr;

void expectRefused(const std::string& error, const std::string& field, const std::string& why) {
  EXPECT_NE(error.find(field + " cannot change any more"), std::string::npos) << error;
  EXPECT_NE(error.find(why), std::string::npos) << error;
}

TEST_F(RunSettingsUpdateStages, RefusedChangesNameTheFieldAndWhy) {
  ASSERT_TRUE(state_->done);
  const State& s = *state_;
  ASSERT_EQ(s.after_training.size(), 4u);
  expectRefused(s.after_training[0], "muscles", "training of run");
  EXPECT_NE(s.after_training[0].find("muscles: 3 in the project, 2 given"), std::string::npos)
      << s.after_training[0];
  expectRefused(s.after_training[1], "seed", "training of run");
  expectRefused(s.after_training[2], "sac_actor_lr", "training of run");
  expectRefused(s.after_training[3], "beta", "training of run");
  ASSERT_EQ(s.after_session.size(), 4u);
  expectRefused(s.after_session[0], "rig", "session 1 of run");
  EXPECT_NE(s.after_session[0].find("\"1234\" in the project, \"weak\" given"), std::string::npos)
      << s.after_session[0];
  expectRefused(s.after_session[1], "max_current_mA", "session 1 of run");
  expectRefused(s.after_session[2], "sessions", "session 1 of run");
  expectRefused(s.after_session[3], "transition_step_s", "session 1 of run");
  ASSERT_EQ(s.after_finetuning.size(), 1u);
  expectRefused(s.after_finetuning[0], "cql_weight", "fine-tuning of run");
  ASSERT_EQ(s.after_evaluation.size(), 1u);
  expectRefused(s.after_evaluation[0], "evaluation_s", "evaluation of run");
  for (const std::string& e : s.allowed) EXPECT_EQ(e, "");
  // refused changes changed nothing: only the label differs from before the evaluation
  const auto differences =
      project::settingDifferences(s.settings_before_evaluation, s.settings_after);
  ASSERT_EQ(differences.size(), 1u);
  EXPECT_EQ(differences[0].field, "label");
  EXPECT_TRUE(project::firstSettingDifference(chosenSettings(), s.settings_after).empty())
      << project::firstSettingDifference(chosenSettings(), s.settings_after);
}

TEST_F(RunSettingsUpdateStages, AnUpdatedRunEqualsARunStartedWithItsSettingsToTheBit) {
  ASSERT_TRUE(state_->done);
  const pipeline::PipelineResult& a = state_->started;
  const pipeline::PipelineResult& b = state_->updated;
  ASSERT_EQ(a.sessions.size(), 2u);
  ASSERT_EQ(b.sessions.size(), 2u);
  fes::testing::expectSameResultToTheBit(a, b);
  // every number of the report (all but wall-clock timings)
  EXPECT_EQ(reportOf(a), reportOf(b));
}

}  // namespace
