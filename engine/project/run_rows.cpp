#include "project/run_rows.h"

#include "project/run_settings_json.h"

namespace fes::project::detail {

Result<RunRows> readRunRows(const store::Store& db, store::RowId run) {
  RunRows rows;
  auto stored = db.loadPipelineRun(run);
  if (!stored) return Error{stored.error()};
  rows.run = std::move(stored).value();
  auto settings = runSettingsFromJson(rows.run.record.settings_json,
                                      db.path() + ": pipeline run " + std::to_string(run));
  if (!settings) return Error{settings.error()};
  rows.settings = std::move(settings).value();
  auto completions = db.stageCompletions(run);
  if (!completions) return Error{completions.error()};
  for (const store::StoredStageCompletion& c : completions.value()) {
    const store::StageCompletionRecord& r = c.record;
    if (r.stage == "measure") {
      rows.measured = true;
    } else if (r.stage == "model") {
      rows.model_id = r.output_id;
      rows.model_s = r.wall_s;
    } else if (r.stage == "training") {
      rows.sac_id = r.output_id;
      rows.train_s = r.wall_s;
    } else if (r.stage == "session" && r.output_id) {
      rows.sessions[r.session_ordinal] = *r.output_id;
      rows.sessions_s += r.wall_s;
    } else if (r.stage == "finetuning") {
      rows.cql_id = r.output_id;
      rows.finetune_s = r.wall_s;
    } else if (r.stage == "evaluation") {
      rows.evaluated = true;
      rows.evaluation_s = r.wall_s;
    }
  }
  return rows;
}

NextStage nextOf(const RunRows& rows) {
  if (!rows.measured) return {StageId::measure, 0};
  if (!rows.model_id) return {StageId::model, 0};
  if (!rows.sac_id) return {StageId::training, 0};
  for (int k = 1; k <= rows.settings.options.plan.sessions; ++k) {
    if (!rows.sessions.count(k)) return {StageId::session, k};
  }
  if (!rows.cql_id) return {StageId::finetuning, 0};
  if (!rows.evaluated) return {StageId::evaluation, 0};
  return {StageId::done, 0};
}

pipeline::PipelineOptions stageOptions(const RunSettings& settings, const StageContext& context) {
  pipeline::PipelineOptions o = settings.options;
  o.cancel = context.cancel;
  o.progress = nullptr;
  if (context.progress) {
    o.progress = [progress = context.progress](pipeline::Stage, double fraction,
                                               const std::string& message) {
      progress(fraction, message);
    };
  }
  o.on_episode = context.episode;
  o.on_sample = nullptr;
  if (context.ride) {
    o.on_sample = [ride = context.ride](const session::RecordingSample& s) {
      ride(s.time_s, s.cadence_rpm, s.crank_angle_deg);
    };
  }
  return o;
}

std::string stageName(const NextStage& stage) {
  if (stage.stage != StageId::session) return toString(stage.stage);
  std::string name = "session ";
  name.append(std::to_string(stage.session_ordinal));
  return name;
}

Result<RunRows> rowsAt(const RiderProject& project, store::RowId run, StageId stage,
                       NextStage* next) {
  auto rows = readRunRows(project.store(), run);
  if (!rows) return Error{rows.error()};
  *next = nextOf(rows.value());
  if (next->stage != stage) {
    return Error{
        project.path() + ": pipeline run " + std::to_string(run) + ": the next stage is " +
        stageName(*next) + ", not " + toString(stage) +
        (next->stage > stage ? " (it is done; a finished stage is never done again)" : "")};
  }
  return rows;
}

Result<StageOutcome> completedOutcome(const RiderProject& project, store::RowId run,
                                      NextStage completed, std::string summary) {
  auto rows = readRunRows(project.store(), run);
  if (!rows) return Error{rows.error()};
  StageOutcome outcome;
  outcome.completed = completed;
  outcome.next = nextOf(rows.value());
  outcome.summary = std::move(summary);
  return outcome;
}

StageOutcome cancelledOutcome(NextStage stage) {
  StageOutcome outcome;
  outcome.completed = stage;
  outcome.next = stage;
  outcome.cancelled = true;
  outcome.summary = stageName(stage) + ": cancelled; nothing stored";
  return outcome;
}

bool cancelled(const StageContext& context) { return context.cancel && context.cancel->load(); }

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Result<store::StoredPattern> sessionBaseOf(const store::Store& db, const RunRows& rows) {
  if (rows.settings.base_pattern_id) return db.loadPattern(*rows.settings.base_pattern_id);
  if (!rows.sac_id) return Error{db.path() + ": the run has no SAC training yet"};
  auto sac = db.loadTrainingRun(*rows.sac_id);
  if (!sac) return Error{sac.error()};
  if (!sac->produced_pattern_id) return Error{db.path() + ": the SAC training has no pattern"};
  return db.loadPattern(*sac->produced_pattern_id);
}

}  // namespace fes::project::detail
