#pragma once
// Internal to engine/project: what the completed stages of one run produced, read from
// its stage_completions rows (each names the row its stage wrote), and the per-stage
// helpers the stage files share.
#include <chrono>
#include <map>
#include <optional>
#include <string>

#include "core/result.h"
#include "project/stages.h"

namespace fes::project::detail {

struct RunRows {
  store::StoredPipelineRun run;
  RunSettings settings;
  std::optional<store::RowId> model_id, sac_id, cql_id;
  std::map<int, store::RowId> sessions;  // ordinal -> sessions.id of the completed ones
  bool measured = false, evaluated = false;
  double model_s = 0.0, train_s = 0.0, sessions_s = 0.0, finetune_s = 0.0, evaluation_s = 0.0;
};

[[nodiscard]] Result<RunRows> readRunRows(const store::Store& db, store::RowId run);
// The pattern the run's sessions vary: the approved base of its settings when it has one
// (schema 3), else the model-based pattern of its SAC training (which must be done).
[[nodiscard]] Result<store::StoredPattern> sessionBaseOf(const store::Store& db,
                                                         const RunRows& rows);

// Where the run resumes, from its rows.
NextStage nextOf(const RunRows& rows);

// The run's options for one stage call: its stored settings with the call's callbacks.
pipeline::PipelineOptions stageOptions(const RunSettings& settings, const StageContext& context);

// The stage's outputs and its completion row, written by `write` inside one transaction;
// nothing is stored when `write` fails or the commit does.
template <class Write>
Result<store::RowId> commitStage(store::Store& db, store::StageCompletionRecord completion,
                                 Write&& write) {
  auto begun = db.beginTransaction();
  if (!begun) return Error{begun.error()};
  store::Store::Transaction transaction = std::move(begun).value();
  Result<std::optional<store::RowId>> output = write();
  if (!output) return Error{output.error()};
  completion.output_id = output.value();
  auto id = db.insertStageCompletion(completion);
  if (!id) return Error{id.error()};
  if (auto committed = transaction.commit(); !committed) return Error{committed.error()};
  return id.value();
}

// "session 3" / "training": a stage as a log names it
std::string stageName(const NextStage& stage);

// The run's rows when its next stage is `stage` (then *next says which session); else an
// error naming the stage it is at (a finished stage is never done again).
[[nodiscard]] Result<RunRows> rowsAt(const RiderProject& project, store::RowId run, StageId stage,
                                     NextStage* next);
// The outcome of a stage that committed: what it completed, where the run goes next.
[[nodiscard]] Result<StageOutcome> completedOutcome(const RiderProject& project, store::RowId run,
                                                    NextStage completed, std::string summary);
StageOutcome cancelledOutcome(NextStage stage);
bool cancelled(const StageContext& context);
double secondsSince(std::chrono::steady_clock::time_point t0);

}  // namespace fes::project::detail
