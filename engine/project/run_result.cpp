// loadRunResult: a run as a PipelineResult, read back from the project (what the report
// files are regenerated from). Everything the method computed is stored exactly (doubles
// as REAL, transitions as float32 blobs, summaries as round-trip JSON), and the session
// plan is recomputed from the stored model-based pattern, as the session stage made it.
#include <set>

#include "project/run_rows.h"
#include "project/stages.h"
#include "project/training_summary.h"

namespace fes::project {

namespace {

std::string textOf(const std::vector<std::uint8_t>& blob) { return {blob.begin(), blob.end()}; }

// the label runPipeline gives an evaluated pattern of this origin
std::string evaluationLabel(store::PatternOrigin origin) {
  switch (origin) {
    case store::PatternOrigin::fine_tuned:
      return "fine_tuned";
    case store::PatternOrigin::emg:
      return "emg";
    default:
      return "model_based";
  }
}

Result<std::vector<rl::LegTransition>> transitionsOf(const store::Store& db,
                                                     store::RowId session_id) {
  auto stored = db.transitions(session_id);
  if (!stored) return Error{stored.error()};
  std::vector<rl::LegTransition> out;
  out.reserve(stored->size());
  for (const store::StoredTransition& t : stored.value()) out.push_back(t.transition);
  return out;
}

}  // namespace

Result<pipeline::PipelineResult> loadRunResult(const RiderProject& project, store::RowId run) {
  const store::Store& db = project.store();
  auto rows_read = detail::readRunRows(db, run);
  if (!rows_read) return Error{rows_read.error()};
  const detail::RunRows& rows = rows_read.value();
  pipeline::PipelineResult r;
  const std::string where = db.path() + ": pipeline run " + std::to_string(run);
  std::optional<store::RowId> model_based_id;
  if (rows.sac_id) {
    auto sac = db.loadTrainingRun(*rows.sac_id);
    if (!sac) return Error{sac.error()};
    auto training = sacSummaryFromJson(sac->summary_json, where);
    if (!training) return Error{training.error()};
    r.training = std::move(training).value();
    r.training.agent = textOf(sac->agent);
    model_based_id = sac->produced_pattern_id;
    if (model_based_id) {
      auto pattern = db.loadPattern(*model_based_id);
      if (!pattern) return Error{pattern.error()};
      r.model_based = pattern->record.pattern;
    }
  }
  auto ids = db.sessionIds(run);
  if (!ids) return Error{ids.error()};
  if (rows.sac_id && !ids->empty()) {
    Pattern base = r.model_based;
    if (rows.settings.base_pattern_id) {  // schema 3: the sessions varied an approved pattern
      auto approved = db.loadPattern(*rows.settings.base_pattern_id);
      if (!approved) return Error{approved.error()};
      base = approved->record.pattern;
    }
    auto plan = pipeline::plannedSessions(rows.settings.options, base);
    if (!plan) return Error{plan.error()};
    // the rides cut short (schema 4 and 5), in the order they were ridden: not sessions
    std::set<store::RowId> complete;
    for (const auto& [ordinal, session_id] : rows.sessions) complete.insert(session_id);
    for (const store::RowId id : ids.value()) {
      if (complete.contains(id)) continue;
      auto stored = db.loadSession(id);
      if (!stored) return Error{stored.error()};
      const store::SessionRecord& record = stored->record;
      if (record.stopped_early.empty() || record.kind != store::SessionKind::adjustment) continue;
      if (record.ordinal < 1 || record.ordinal > static_cast<int>(plan->size())) continue;
      pipeline::SessionResult s;
      s.plan = plan.value()[static_cast<std::size_t>(record.ordinal - 1)];
      s.recording = stored->recording;
      s.mean_rpm = record.mean_rpm.value_or(0.0);
      s.sd_rpm = record.sd_rpm.value_or(0.0);
      s.stopped_early = record.stopped_early;
      r.stopped_sessions.push_back(std::move(s));
    }
    for (const auto& [ordinal, session_id] : rows.sessions) {
      auto stored = db.loadSession(session_id);
      if (!stored) return Error{stored.error()};
      auto transitions = transitionsOf(db, session_id);
      if (!transitions) return Error{transitions.error()};
      pipeline::SessionResult s;
      if (ordinal < 1 || ordinal > static_cast<int>(plan->size())) {
        return Error{where + ": session " + std::to_string(ordinal) + " is not in the plan"};
      }
      s.plan = plan.value()[static_cast<std::size_t>(ordinal - 1)];
      s.recording = stored->recording;
      s.mean_rpm = stored->record.mean_rpm.value_or(0.0);
      s.sd_rpm = stored->record.sd_rpm.value_or(0.0);
      s.first_transition = r.transitions.size();
      s.transitions = static_cast<int>(transitions->size());
      r.transitions.insert(r.transitions.end(), transitions->begin(), transitions->end());
      r.sessions.push_back(std::move(s));
      if (r.rig.empty()) {
        auto snapshot = db.rigSnapshot(session_id);
        if (!snapshot) return Error{snapshot.error()};
        if (snapshot.value()) r.rig = snapshot.value()->rig;
      }
    }
  }
  if (rows.cql_id) {
    auto cql = db.loadTrainingRun(*rows.cql_id);
    if (!cql) return Error{cql.error()};
    if (auto ok = cqlSummaryFromJson(cql->summary_json, where, &r.finetune, &r.fine_tuned); !ok) {
      return Error{ok.error()};
    }
    r.finetune.agent = textOf(cql->agent);
    r.finetune.cql_agent = textOf(cql->continuation);
    if (cql->produced_pattern_id) {
      auto pattern = db.loadPattern(*cql->produced_pattern_id);
      if (!pattern) return Error{pattern.error()};
      r.fine_tuned.pattern = pattern->record.pattern;
    }
  }
  auto evaluations = db.evaluations(run);
  if (!evaluations) return Error{evaluations.error()};
  for (const store::StoredEvaluation& stored : evaluations.value()) {
    auto pattern = db.loadPattern(stored.record.pattern_id);
    if (!pattern) return Error{pattern.error()};
    pipeline::Evaluation e;
    e.label = evaluationLabel(pattern->record.origin);
    e.pattern = pattern->record.pattern;
    if (stored.record.session_id) {
      auto session = db.loadSession(*stored.record.session_id);
      if (!session) return Error{session.error()};
      e.recording = session->recording;
      if (r.rig.empty()) {
        auto snapshot = db.rigSnapshot(*stored.record.session_id);
        if (!snapshot) return Error{snapshot.error()};
        if (snapshot.value()) r.rig = snapshot.value()->rig;
      }
    }
    e.mean_rpm = stored.record.mean_rpm;
    e.sd_rpm = stored.record.sd_rpm;
    r.evaluations.push_back(std::move(e));
  }
  // the start check's rides (schema 6), per angle the model-based then the fine-tuned one;
  // its verdict is recomputed from their stored cadences by the same rule
  pipeline::StartCheck check;
  for (const store::RowId id : ids.value()) {
    auto stored = db.loadSession(id);
    if (!stored) return Error{stored.error()};
    const store::SessionRecord& record = stored->record;
    if (record.kind != store::SessionKind::start_check) continue;
    auto pattern = db.loadPattern(record.pattern_id);
    if (!pattern) return Error{pattern.error()};
    const bool is_fine_tuned = pattern->record.origin == store::PatternOrigin::fine_tuned;
    check.ride_s = record.planned_s;
    if (!is_fine_tuned) check.start_deg.push_back(record.start_crank_deg);
    (is_fine_tuned ? check.fine_tuned_rpm : check.model_based_rpm)
        .push_back(record.mean_rpm.value_or(0.0));
    (is_fine_tuned ? check.fine_tuned_rides : check.model_based_rides).push_back(stored->recording);
  }
  if (!check.start_deg.empty()) {
    if (check.fine_tuned_rpm.size() != check.start_deg.size()) {
      return Error{where + ": the start check has " + std::to_string(check.start_deg.size()) +
                   " model-based and " + std::to_string(check.fine_tuned_rpm.size()) +
                   " fine-tuned rides"};
    }
    pipeline::judgeStartCheck(&check);
    r.start_check = std::move(check);
  }
  r.timings.train_s = rows.train_s;
  r.timings.sessions_s = rows.sessions_s;
  r.timings.finetune_s = rows.finetune_s;
  r.timings.evaluation_s = rows.evaluation_s;
  r.timings.total_s = rows.train_s + rows.sessions_s + rows.finetune_s + rows.evaluation_s;
  return r;
}

}  // namespace fes::project
