// A session the safety layer stops with a stop the rig clears (here: the virtual cyclist's
// crank sensor goes stale 3 s into the ride) is not one of the ten sessions: it is kept as
// stopped early with its reason and what it rode, the same planned session (variant, start
// angle, rest) is ridden again, fine-tuning gets the transitions of ten complete sessions
// only, and a session stopped max_session_stops times in a row ends the method. Checked on
// the pipeline (runRiderStages) and on the rider project's stages (schema 5), which must
// agree to the bit.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <set>

#include "../support/pipeline_result_bits.h"
#include "../support/reduced_method.h"
#include "../support/shipped_resources.h"
#include "pipeline/pipeline.h"
#include "project/stages.h"
#include "virtual_rig/virtual_rig.h"

namespace {

using namespace fes;
namespace fs = std::filesystem;

constexpr double kStaleFrom_s = 3.0;

// The virtual rig, whose crank sensor goes stale kStaleFrom_s into the chosen rides
// (counted from 1 over every prepareSession: sessions, re-rides and evaluations); every
// other ride starts with the failures cleared. A stale sensor is a stop the rig clears.
class StoppingRig final : public session::SessionRig {
 public:
  explicit StoppingRig(std::set<int> stopped_rides) : stopped_(std::move(stopped_rides)) {
    auto rig =
        devices::VirtualRig::create(fes::testing::shippedDefaultSetup(), "fatigable", {},
                                    devices::limitsFromSettings({}, "default settings").value());
    EXPECT_TRUE(rig) << rig.error();
    rig_ = std::move(rig).value();
  }
  session::RigPorts ports() override { return rig_->ports(); }
  void rest(double seconds) override { rig_->rest(seconds); }
  void prepareSession(double start_crank_deg) override {
    rig_->cyclist().clearFailures();
    rig_->prepareSession(start_crank_deg);
    if (stopped_.contains(++rides_)) rig_->cyclist().injectStaleSensor(kStaleFrom_s);
  }
  bool clearSafetyStop() override { return rig_->clearSafetyStop(); }
  std::string describe() const override { return rig_->describe(); }
  std::optional<std::string> saveState() const override { return rig_->saveState(); }
  bool restoreState(const std::string& state) override { return rig_->restoreState(state); }
  int rides() const { return rides_; }

 private:
  std::unique_ptr<devices::VirtualRig> rig_;
  std::set<int> stopped_;
  int rides_ = 0;
};

using fes::testing::reducedPipelineOptions;
using fes::testing::untrainedAgentWithShippedPattern;

// The ride of the stopped session and the complete one of the same plan entry.
void expectStoppedThenComplete(const pipeline::SessionResult& stopped,
                               const pipeline::SessionResult& complete, int ordinal) {
  EXPECT_EQ(stopped.plan.ordinal, ordinal);
  EXPECT_EQ(stopped.stopped_early, "safety stop");
  EXPECT_TRUE(stopped.recording.stopped_by_safety);
  EXPECT_NE(stopped.recording.stop_reason.find("stale"), std::string::npos)
      << stopped.recording.stop_reason;
  ASSERT_FALSE(stopped.recording.samples.empty());
  // stale from 3 s: the layer's crank deadline stops it within a few 25-ms updates
  EXPECT_GT(stopped.recording.samples.back().time_s, kStaleFrom_s);
  EXPECT_LT(stopped.recording.samples.back().time_s, kStaleFrom_s + 0.5);
  EXPECT_EQ(stopped.transitions, 0) << "a stopped ride gives fine-tuning nothing";
  // ridden again as planned: the same variant, start angle and rest
  EXPECT_EQ(complete.plan.ordinal, ordinal);
  EXPECT_EQ(complete.plan.pattern, stopped.plan.pattern);
  EXPECT_EQ(complete.plan.start_crank_deg, stopped.plan.start_crank_deg);
  EXPECT_EQ(complete.plan.rest_before_s, stopped.plan.rest_before_s);
  EXPECT_EQ(complete.stopped_early, "");
  EXPECT_FALSE(pipeline::stoppedForAFault(complete.recording)) << complete.recording.stop_reason;
  if (!complete.recording.stopped_by_safety) {
    EXPECT_NEAR(complete.recording.samples.back().time_s, complete.plan.seconds, 1e-9);
  }
}

// Ten complete sessions whose transitions, and only theirs, are the run's.
void expectTenCompleteSessions(const pipeline::PipelineResult& r) {
  ASSERT_EQ(r.sessions.size(), 10u);
  std::size_t next_transition = 0;
  int stalls = 0;
  for (std::size_t k = 0; k < r.sessions.size(); ++k) {
    const pipeline::SessionResult& s = r.sessions[k];
    EXPECT_EQ(s.plan.ordinal, static_cast<int>(k) + 1);
    EXPECT_EQ(s.stopped_early, "") << k;
    EXPECT_FALSE(pipeline::stoppedForAFault(s.recording)) << k << ": " << s.recording.stop_reason;
    EXPECT_EQ(s.first_transition, next_transition) << k;
    // two per 50-ms step (one per leg): 400 for the 401 samples of 10 s
    EXPECT_EQ(s.transitions, 2 * ((static_cast<int>(s.recording.samples.size()) - 1) / 2)) << k;
    if (s.recording.stopped_by_safety) {
      // a crank stall: the rider's response to the variant, one of the sessions (pipeline.h)
      EXPECT_EQ(s.recording.stop_reason.rfind("crank stall", 0), 0u) << k;
      ++stalls;
    } else {
      EXPECT_NEAR(s.recording.samples.back().time_s, s.plan.seconds, 1e-9) << k;
      EXPECT_EQ(s.transitions, 400) << k;
    }
    next_transition += static_cast<std::size_t>(s.transitions);
  }
  EXPECT_EQ(r.transitions.size(), next_transition);
  std::printf("ten complete sessions, %d of them stopped by a crank stall, %zu transitions\n",
              stalls, r.transitions.size());
}

TEST(SessionStops, AClearedStopIsKeptApartAndTheSameSessionRiddenAgain) {
  const rl::TrainingResult training = untrainedAgentWithShippedPattern();
  StoppingRig clean({});
  const auto reference = pipeline::runRiderStages(clean, reducedPipelineOptions(), training);
  ASSERT_TRUE(reference) << reference.error();
  StoppingRig rig({3});  // session 3's first ride
  const auto r = pipeline::runRiderStages(rig, reducedPipelineOptions(), training);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(rig.rides(), 10 + 1 + 2 + 6)
      << "ten sessions, one re-ride, two evaluations, six start-check rides";
  expectTenCompleteSessions(r.value());
  ASSERT_EQ(r->stopped_sessions.size(), 1u);
  expectStoppedThenComplete(r->stopped_sessions[0], r->sessions[2], 3);
  // ridden now (not read back): the cause the pipeline decided on is the layer's
  EXPECT_EQ(r->stopped_sessions[0].recording.stop_cause, session::StopCause::stale_crank_data);
  for (const pipeline::SessionResult& s : r->sessions) {
    if (s.recording.stopped_by_safety) {
      EXPECT_EQ(s.recording.stop_cause, session::StopCause::crank_stall) << s.recording.session;
    }
  }
  EXPECT_TRUE(reference->stopped_sessions.empty());
  // sessions 1 and 2 rode before the stop: the same to the bit as on the clean rig
  for (std::size_t k = 0; k < 2; ++k) {
    fes::testing::expectSameRecording(r->sessions[k].recording, reference->sessions[k].recording);
  }
  std::printf("stopped at %.3f s (%s); transitions %zu, without the stop %zu\n",
              r->stopped_sessions[0].recording.samples.back().time_s,
              r->stopped_sessions[0].recording.stop_reason.c_str(), r->transitions.size(),
              reference->transitions.size());
  ASSERT_EQ(r->evaluations.size(), 2u);
}

TEST(SessionStops, ASessionStoppedTooOftenInARowEndsTheMethod) {
  const rl::TrainingResult training = untrainedAgentWithShippedPattern();
  {
    StoppingRig rig({3, 4, 5});  // session 3 three times
    const auto r = pipeline::runRiderStages(rig, reducedPipelineOptions(), training);
    ASSERT_FALSE(r);
    EXPECT_EQ(rig.rides(), 5) << "no fourth ride of session 3, no later session";
    EXPECT_NE(r.error().find("session 3: "), std::string::npos) << r.error();
    EXPECT_NE(r.error().find("stale"), std::string::npos) << r.error();
    EXPECT_NE(r.error().find("3 times in a row"), std::string::npos) << r.error();
  }
  {
    StoppingRig rig({3, 4, 5});  // one stop under the bound rides on
    pipeline::PipelineOptions options = reducedPipelineOptions();
    options.max_session_stops = 4;
    const auto r = pipeline::runRiderStages(rig, options, training);
    ASSERT_TRUE(r) << r.error();
    expectTenCompleteSessions(r.value());
    ASSERT_EQ(r->stopped_sessions.size(), 3u);
    for (const auto& stopped : r->stopped_sessions) {
      expectStoppedThenComplete(stopped, r->sessions[2], 3);
    }
  }
  {
    pipeline::PipelineOptions options = reducedPipelineOptions();
    options.max_session_stops = 0;
    StoppingRig rig({});
    const auto r = pipeline::runRiderStages(rig, options, training);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().find("max_session_stops must be in [1, 10]"), std::string::npos)
        << r.error();
    EXPECT_EQ(rig.rides(), 0);
  }
}

std::string projectPath(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("fes_session_stops_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::remove(dir / name);
  return (dir / name).string();
}

TEST(SessionStops, TheProjectKeepsTheStoppedRideAndRidesTheSessionAgain) {
  const pipeline::PipelineOptions options = reducedPipelineOptions();
  // the reference: the whole method in one call, on a rig that stops rides 2 and 6
  // (session 2 once; session 5's first ride, after session 2's re-ride)
  const std::set<int> stopped = {2, 6};
  auto model = CyclingModel::build(fes::testing::shippedDefaultSetup());
  ASSERT_TRUE(model) << model.error();
  StoppingRig reference_rig(stopped);
  const auto reference = pipeline::runPipeline(model.value(), reference_rig, options);
  ASSERT_TRUE(reference) << reference.error();

  const std::string path = projectPath("rider.fescycle");
  auto created = project::RiderProject::create(path, "Bea");
  ASSERT_TRUE(created) << created.error();
  project::RiderProject p = std::move(created).value();
  project::RunSettings settings;
  settings.options = options;
  settings.rig_spec = "fatigable";
  settings.label = "test";
  auto run = project::measureStage(p, fes::testing::shippedDefaultSetup(), settings);
  ASSERT_TRUE(run) << run.error();
  StoppingRig rig(stopped);
  const project::StageContext context;
  ASSERT_TRUE(project::modelStage(p, run.value()));
  ASSERT_TRUE(project::trainingStage(p, run.value(), context));
  std::vector<project::StageOutcome> session_outcomes;
  while (project::nextStage(p, run.value())->stage == project::StageId::session) {
    auto outcome = project::sessionStage(p, run.value(), rig, context);
    ASSERT_TRUE(outcome) << outcome.error();
    session_outcomes.push_back(outcome.value());
    ASSERT_LE(session_outcomes.size(), 12u);
  }
  ASSERT_EQ(session_outcomes.size(), 12u);
  for (std::size_t i = 0; i < session_outcomes.size(); ++i) {
    const project::StageOutcome& o = session_outcomes[i];
    const bool is_stop = i == 1 || i == 5;  // the rides the rig stopped
    EXPECT_EQ(o.stopped, is_stop) << i << ": " << o.summary;
    if (!is_stop) continue;
    const int k = i == 1 ? 2 : 5;
    EXPECT_EQ(o.completed, (project::NextStage{project::StageId::session, k}));
    EXPECT_EQ(o.next, o.completed) << "the same session is next";
    EXPECT_NE(o.stop_reason.find("stale"), std::string::npos) << o.stop_reason;
    EXPECT_NE(o.summary.find("session " + std::to_string(k) + ": "), std::string::npos)
        << o.summary;
    EXPECT_NE(o.summary.find("ride it again"), std::string::npos) << o.summary;
  }
  ASSERT_TRUE(project::fineTuneStage(p, run.value(), context));
  ASSERT_TRUE(project::evaluationStage(p, run.value(), rig, context));
  EXPECT_EQ(rig.rides(), reference_rig.rides());

  // in the store: two stopped-early rows, cause "safety stop", with their stop and samples
  // and the rig's state after them, but no transitions and no stage completion
  const store::Store& db = p.store();
  int kept = 0;
  const auto ids = db.sessionIds(run.value());
  ASSERT_TRUE(ids) << ids.error();
  for (const store::RowId id : ids.value()) {
    const auto s = db.loadSession(id);
    ASSERT_TRUE(s) << s.error();
    if (s->record.stopped_early.empty()) continue;
    ++kept;
    EXPECT_EQ(s->record.stopped_early, "safety stop");
    EXPECT_EQ(s->record.ordinal, kept == 1 ? 2 : 5);
    EXPECT_TRUE(s->recording.stopped_by_safety);
    EXPECT_GT(s->recording.samples.size(), 100u);  // 3 s of 25-ms updates
    EXPECT_TRUE(db.transitions(id).value().empty());
    EXPECT_TRUE(db.rigSnapshot(id).value().has_value());
  }
  EXPECT_EQ(kept, 2);
  EXPECT_EQ(db.countRows("stage_completions").value(), 1 + 1 + 1 + 10 + 1 + 1);

  // read back: the same run as the one call, to the bit, stopped rides included
  auto loaded = project::loadRunResult(p, run.value());
  ASSERT_TRUE(loaded) << loaded.error();
  expectTenCompleteSessions(loaded.value());
  fes::testing::expectSameResultToTheBit(reference.value(), loaded.value());
  ASSERT_EQ(reference->stopped_sessions.size(), 2u);
  ASSERT_EQ(loaded->stopped_sessions.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& a = reference->stopped_sessions[i];
    const auto& b = loaded->stopped_sessions[i];
    EXPECT_EQ(a.plan.ordinal, b.plan.ordinal);
    EXPECT_EQ(a.stopped_early, b.stopped_early);
    fes::testing::expectSameRecording(a.recording, b.recording);
    expectStoppedThenComplete(b, loaded->sessions[static_cast<std::size_t>(b.plan.ordinal - 1)],
                              b.plan.ordinal);
  }
  fs::remove_all(fs::path(path).parent_path());
}

}  // namespace
