// The stages that need no rig: where a run stands, measure, model, training, fine-tuning.
// The rig's stages (sessions, evaluation) are in rig_stages.cpp.
#include "project/stages.h"

#include <chrono>
#include <cmath>

#include "pipeline/run_settings.h"
#include "project/approved_base.h"
#include "project/run_rows.h"
#include "project/training_summary.h"

namespace fes::project {

namespace {

using Clock = std::chrono::steady_clock;
using detail::cancelled;
using detail::cancelledOutcome;
using detail::completedOutcome;
using detail::secondsSince;

std::vector<std::uint8_t> bytesOf(const std::string& blob) { return {blob.begin(), blob.end()}; }

// The run's rows when its next stage is `stage`.
Result<detail::RunRows> rowsAt(const RiderProject& project, store::RowId run, StageId stage) {
  NextStage next;
  return detail::rowsAt(project, run, stage, &next);
}

}  // namespace

Result<NextStage> nextStage(const RiderProject& project, store::RowId run) {
  auto rows = detail::readRunRows(project.store(), run);
  if (!rows) return Error{rows.error()};
  return detail::nextOf(rows.value());
}

Result<store::RowId> measureStage(RiderProject& project, const Setup& setup,
                                  const RunSettings& settings) {
  if (settings.base_pattern_id) return project.startRun(setup, settings);
  // schema 3: a new run's sessions vary the therapist-approved pattern when there is one
  auto base = approvedBase(project, settings);
  if (!base) return Error{base.error()};
  if (!base->pattern_id) return project.startRun(setup, settings);
  RunSettings with_base = settings;
  with_base.base_pattern_id = base->pattern_id;
  with_base.base_approval_id = base->approval_id;
  // an approved therapist's edit rides with the stimulation the therapist set for it
  if (base->stimulation) with_base.options.stimulation = *base->stimulation;
  return project.startRun(setup, with_base);
}

Result<CyclingModel> runModel(const RiderProject& project, store::RowId run) {
  auto setup = project.runSetup(run);
  if (!setup) return Error{setup.error()};
  return CyclingModel::build(setup.value(), ModelOptions{},
                             project.path() + ": pipeline run " + std::to_string(run));
}

Result<StageOutcome> modelStage(RiderProject& project, store::RowId run) {
  auto rows = rowsAt(project, run, StageId::model);
  if (!rows) return Error{rows.error()};
  const auto t0 = Clock::now();
  auto model = runModel(project, run);
  if (!model) return Error{model.error()};
  const double wall_s = secondsSince(t0);
  const int muscles = rows->settings.options.muscles;
  const std::string description =
      "18 Hill-type muscles, " + std::to_string(muscles) + " stimulated groups per leg";
  auto done = detail::commitStage(
      project.store(), {run, "model", 0, wall_s, "model: " + description, std::nullopt},
      [&]() -> Result<std::optional<store::RowId>> {
        auto id = project.store().insertModel({*rows->run.record.setup_id, "{}", description});
        if (!id) return Error{id.error()};
        return std::optional<store::RowId>(id.value());
      });
  if (!done) return Error{done.error()};
  return completedOutcome(project, run, {StageId::model, 0}, "model: " + description);
}

Result<StageOutcome> trainingStage(RiderProject& project, store::RowId run,
                                   const StageContext& context) {
  auto rows = rowsAt(project, run, StageId::training);
  if (!rows) return Error{rows.error()};
  auto model = runModel(project, run);
  if (!model) return Error{model.error()};
  const pipeline::PipelineOptions options = detail::stageOptions(rows->settings, context);
  const auto t0 = Clock::now();
  const rl::TrainingResult training = pipeline::trainModelBased(model.value(), options);
  const double wall_s = secondsSince(t0);
  if (training.cancelled || cancelled(context)) return cancelledOutcome({StageId::training, 0});
  auto pattern = pipeline::modelBasedPattern(training);
  if (!pattern) return Error{pattern.error()};
  const std::string summary =
      "training: " + std::to_string(training.episodes) + " episodes, best test return " +
      std::to_string(training.test_returns.empty()
                         ? 0
                         : static_cast<int>(std::lround(training.test_returns.back())));
  store::Store& db = project.store();
  auto done = detail::commitStage(
      db, {run, "training", 0, wall_s, summary, std::nullopt},
      [&]() -> Result<std::optional<store::RowId>> {
        auto pattern_id =
            db.insertPattern({pattern.value(), store::PatternOrigin::model_based, std::nullopt});
        if (!pattern_id) return Error{pattern_id.error()};
        store::TrainingRunRecord sac;
        sac.kind = store::TrainingKind::sac;
        sac.pipeline_run_id = run;
        sac.setup_id = rows->run.record.setup_id;
        sac.model_id = rows->model_id;
        sac.produced_pattern_id = pattern_id.value();
        sac.agent = bytesOf(training.agent);
        sac.wall_s = training.wall_s;
        sac.settings_json = pipeline::sacSettingsJson(options);
        sac.summary_json = sacSummaryJson(training);
        auto id = db.insertTrainingRun(sac);
        if (!id) return Error{id.error()};
        return std::optional<store::RowId>(id.value());
      });
  if (!done) return Error{done.error()};
  return completedOutcome(project, run, {StageId::training, 0}, summary);
}

Result<StageOutcome> fineTuneStage(RiderProject& project, store::RowId run,
                                   const StageContext& context) {
  auto rows = rowsAt(project, run, StageId::finetuning);
  if (!rows) return Error{rows.error()};
  store::Store& db = project.store();
  auto sac = db.loadTrainingRun(*rows->sac_id);
  if (!sac) return Error{sac.error()};
  if (!sac->produced_pattern_id) return Error{db.path() + ": the SAC training has no pattern"};
  std::vector<rl::LegTransition> transitions;
  for (const auto& [ordinal, session_id] : rows->sessions) {
    auto stored = db.transitions(session_id);
    if (!stored) return Error{stored.error()};
    for (const store::StoredTransition& t : stored.value()) transitions.push_back(t.transition);
  }
  const pipeline::PipelineOptions options = detail::stageOptions(rows->settings, context);
  const auto t0 = Clock::now();
  const std::string agent(sac->agent.begin(), sac->agent.end());
  auto tuned = pipeline::fineTuneOnSessions(options, agent, transitions);
  if (!tuned) return Error{tuned.error()};
  const double wall_s = secondsSince(t0);
  if (tuned->finetune.cancelled || cancelled(context)) {
    return cancelledOutcome({StageId::finetuning, 0});
  }
  const rl::OfflineFineTuneResult& finetune = tuned->finetune;
  const rl::ExtractedPattern& fine_tuned = tuned->fine_tuned;
  const std::string summary = "fine-tuning: " + std::to_string(finetune.steps) +
                              " gradient steps on " + std::to_string(transitions.size()) +
                              " transitions";
  auto done = detail::commitStage(
      db, {run, "finetuning", 0, wall_s, summary, std::nullopt},
      [&]() -> Result<std::optional<store::RowId>> {
        store::TrainingRunRecord cql;
        cql.kind = store::TrainingKind::cql;
        cql.pipeline_run_id = run;
        cql.setup_id = rows->run.record.setup_id;
        cql.model_id = rows->model_id;
        cql.from_pattern_id = sac->produced_pattern_id;
        if (!fine_tuned.pattern.muscles.empty()) {
          auto id = db.insertPattern(
              {fine_tuned.pattern, store::PatternOrigin::fine_tuned, sac->produced_pattern_id});
          if (!id) return Error{id.error()};
          cql.produced_pattern_id = id.value();
        }
        cql.agent = bytesOf(finetune.agent);
        cql.continuation = bytesOf(finetune.cql_agent);
        cql.wall_s = finetune.wall_s;
        cql.settings_json = pipeline::cqlSettingsJson(options);
        cql.summary_json = cqlSummaryJson(finetune, fine_tuned);
        auto id = db.insertTrainingRun(cql);
        if (!id) return Error{id.error()};
        return std::optional<store::RowId>(id.value());
      });
  if (!done) return Error{done.error()};
  return completedOutcome(project, run, {StageId::finetuning, 0}, summary);
}

Result<StageOutcome> runNextStage(RiderProject& project, store::RowId run, session::SessionRig& rig,
                                  const StageContext& context) {
  auto next = nextStage(project, run);
  if (!next) return Error{next.error()};
  switch (next->stage) {
    case StageId::model:
      return modelStage(project, run);
    case StageId::training:
      return trainingStage(project, run, context);
    case StageId::session:
      return sessionStage(project, run, rig, context);
    case StageId::finetuning:
      return fineTuneStage(project, run, context);
    case StageId::evaluation:
      return evaluationStage(project, run, rig, context);
    case StageId::measure:
    case StageId::done:
      break;
  }
  return Error{project.path() + ": pipeline run " + std::to_string(run) + " has no next stage to " +
               "run (it is " + toString(next->stage) + ")"};
}

}  // namespace fes::project
