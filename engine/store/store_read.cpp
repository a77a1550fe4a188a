// The readers: what the pipeline, the report and the tests load back.
#include <sqlite3.h>

#include "store/float_blob.h"
#include "store/sqlite_statement.h"
#include "store/store.h"

namespace fes::store {

using detail::Statement;

namespace {

std::string rowName(const char* table, RowId id) {
  return std::string(table) + " id " + std::to_string(id);
}

// A float vector column of `dim` entries into `out`; false when its size does not match.
bool readFloats(const Statement& row, int column, int dim, float* out) {
  if (row.columnBytes(column) != 4 * dim) return false;
  const auto* bytes = static_cast<const unsigned char*>(row.columnBlob(column));
  if (dim > 0 && bytes == nullptr) return false;
  detail::decodeFloats(bytes, dim, out);
  return true;
}

}  // namespace

Result<Setup> Store::loadSetup(RowId id) const {
  Statement select(db_.get(), "SELECT setup_json FROM setups WHERE id = ?1");
  if (!select.prepared()) return failure("load setup");
  select.bind(1, id);
  const int rc = select.step();
  if (rc == SQLITE_DONE) return Error{path_ + ": no setup with id " + std::to_string(id)};
  if (rc != SQLITE_ROW) return failure("load " + rowName("setups", id));
  return parseSetup(select.columnText(0), path_ + ": " + rowName("setups", id));
}

Result<StoredPattern> Store::loadPattern(RowId id) const {
  Statement select(db_.get(),
                   "SELECT created_at, origin, parent_pattern_id, pattern_json FROM patterns "
                   "WHERE id = ?1");
  if (!select.prepared()) return failure("load pattern");
  select.bind(1, id);
  const int rc = select.step();
  const std::string where = path_ + ": " + rowName("patterns", id);
  if (rc == SQLITE_DONE) return Error{path_ + ": no pattern with id " + std::to_string(id)};
  if (rc != SQLITE_ROW) return failure("load " + rowName("patterns", id));
  const std::optional<PatternOrigin> origin = patternOriginFromString(select.columnText(1));
  if (!origin) return Error{where + ": unknown origin \"" + select.columnText(1) + "\""};
  Result<Pattern> pattern = parsePattern(select.columnText(3), where);
  if (!pattern) return Error{pattern.error()};
  StoredPattern stored;
  stored.id = id;
  stored.created_at = select.columnText(0);
  stored.record.pattern = std::move(pattern).value();
  stored.record.origin = *origin;
  stored.record.parent_pattern_id = select.columnOptionalInt64(2);
  return stored;
}

Result<TrainingRunRecord> Store::loadTrainingRun(RowId id) const {
  Statement select(db_.get(),
                   "SELECT kind, pipeline_run_id, setup_id, model_id, from_pattern_id, "
                   "produced_pattern_id, settings_json, summary_json, agent, wall_s, "
                   "continuation FROM training_runs WHERE id = ?1");
  if (!select.prepared()) return failure("load training run");
  select.bind(1, id);
  const int rc = select.step();
  if (rc == SQLITE_DONE) return Error{path_ + ": no training run with id " + std::to_string(id)};
  if (rc != SQLITE_ROW) return failure("load " + rowName("training_runs", id));
  const std::optional<TrainingKind> kind = trainingKindFromString(select.columnText(0));
  if (!kind) {
    return Error{path_ + ": " + rowName("training_runs", id) + ": unknown kind \"" +
                 select.columnText(0) + "\""};
  }
  TrainingRunRecord run;
  run.kind = *kind;
  run.pipeline_run_id = select.columnOptionalInt64(1);
  run.setup_id = select.columnOptionalInt64(2);
  run.model_id = select.columnOptionalInt64(3);
  run.from_pattern_id = select.columnOptionalInt64(4);
  run.produced_pattern_id = select.columnOptionalInt64(5);
  run.settings_json = select.columnText(6);
  run.summary_json = select.columnText(7);
  const auto* agent = static_cast<const std::uint8_t*>(select.columnBlob(8));
  if (agent != nullptr) run.agent.assign(agent, agent + select.columnBytes(8));
  run.wall_s = select.columnDouble(9);
  const auto* continuation = static_cast<const std::uint8_t*>(select.columnBlob(10));
  if (continuation != nullptr) {
    run.continuation.assign(continuation, continuation + select.columnBytes(10));
  }
  return run;
}

Result<StoredSession> Store::loadSession(RowId id) const {
  Statement select(db_.get(),
                   "SELECT created_at, pipeline_run_id, ordinal, label, pattern_id, rider_id, "
                   "kind, planned_s, start_crank_deg, sample_period_s, assisted, mean_rpm, "
                   "sd_rpm, stopped_by_safety, stop_reason, stopped_early FROM sessions "
                   "WHERE id = ?1");
  if (!select.prepared()) return failure("load session");
  select.bind(1, id);
  const int rc = select.step();
  if (rc == SQLITE_DONE) return Error{path_ + ": no session with id " + std::to_string(id)};
  if (rc != SQLITE_ROW) return failure("load " + rowName("sessions", id));
  const std::optional<SessionKind> kind = sessionKindFromString(select.columnText(6));
  if (!kind) {
    return Error{path_ + ": " + rowName("sessions", id) + ": unknown kind \"" +
                 select.columnText(6) + "\""};
  }
  StoredSession stored;
  stored.id = id;
  stored.created_at = select.columnText(0);
  SessionRecord& record = stored.record;
  record.pipeline_run_id = select.columnOptionalInt64(1);
  record.ordinal = select.columnInt(2);
  record.pattern_id = select.columnInt64(4);
  record.rider_id = select.columnInt64(5);
  record.kind = *kind;
  record.planned_s = select.columnDouble(7);
  record.start_crank_deg = select.columnDouble(8);
  record.assisted = select.columnInt(10) != 0;
  record.mean_rpm = select.columnOptionalDouble(11);
  record.sd_rpm = select.columnOptionalDouble(12);
  record.stopped_early = select.columnText(15);
  session::Recording& recording = stored.recording;
  recording.session = select.columnText(3);
  recording.sample_period_s = select.columnDouble(9);
  recording.stopped_by_safety = select.columnInt(13) != 0;
  recording.stop_reason = select.columnText(14);
  // stop_cause is not stored and stays none: nothing classifies a reloaded ride (recording.h)

  Result<StoredPattern> pattern = loadPattern(record.pattern_id);
  if (!pattern) return Error{pattern.error()};
  recording.pattern = std::move(pattern).value().record.pattern;
  Result<std::vector<session::RecordingSample>> samples = sessionSamples(id);
  if (!samples) return Error{samples.error()};
  recording.samples = std::move(samples).value();
  return stored;
}

Result<std::vector<session::RecordingSample>> Store::sessionSamples(RowId id) const {
  {
    Statement exists(db_.get(), "SELECT 1 FROM sessions WHERE id = ?1");
    if (!exists.prepared()) return failure("load samples");
    exists.bind(1, id);
    const int rc = exists.step();
    if (rc == SQLITE_DONE) return Error{path_ + ": no session with id " + std::to_string(id)};
    if (rc != SQLITE_ROW) return failure("load samples of " + rowName("sessions", id));
  }
  Statement select(db_.get(),
                   "SELECT time_s, crank_angle_deg, cadence_rpm, stim_quadriceps_right, "
                   "stim_hamstrings_right, stim_gluteus_maximus_right, stim_quadriceps_left, "
                   "stim_hamstrings_left, stim_gluteus_maximus_left, assisted, start_up "
                   "FROM session_samples WHERE session_id = ?1 ORDER BY sample_index");
  if (!select.prepared()) return failure("load samples");
  select.bind(1, id);
  std::vector<session::RecordingSample> samples;
  int rc = SQLITE_OK;
  while ((rc = select.step()) == SQLITE_ROW) {
    session::RecordingSample s;
    s.time_s = select.columnDouble(0);
    s.crank_angle_deg = select.columnDouble(1);
    s.cadence_rpm = select.columnDouble(2);
    for (int g = 0; g < kMuscleGroupCount; ++g) {
      s.stimulation_right[static_cast<std::size_t>(g)] = select.columnDouble(3 + g);
      s.stimulation_left[static_cast<std::size_t>(g)] =
          select.columnDouble(3 + kMuscleGroupCount + g);
    }
    s.assisted = select.columnInt(9) != 0;
    s.start_up = select.columnInt(10) != 0;
    samples.push_back(s);
  }
  if (rc != SQLITE_DONE) return failure("load samples of " + rowName("sessions", id));
  return samples;
}

Result<std::vector<RowId>> Store::sessionIds(std::optional<RowId> pipeline_run_id) const {
  Statement select(db_.get(), pipeline_run_id
                                  ? "SELECT id FROM sessions WHERE pipeline_run_id = ?1 ORDER BY id"
                                  : "SELECT id FROM sessions ORDER BY id");
  if (!select.prepared()) return failure("list sessions");
  if (pipeline_run_id) select.bind(1, *pipeline_run_id);
  std::vector<RowId> ids;
  int rc = SQLITE_OK;
  while ((rc = select.step()) == SQLITE_ROW) ids.push_back(select.columnInt64(0));
  if (rc != SQLITE_DONE) return failure("list sessions");
  return ids;
}

Result<std::vector<StoredTransition>> Store::transitions(std::optional<RowId> session_id) const {
  // 'right' sorts after 'left': DESC puts each step's right leg first, as inserted
  constexpr const char* kColumns =
      "SELECT session_id, step, leg, state_dim, action_dim, state, action, reward, next_state, "
      "done FROM transitions ";
  const std::string sql = std::string(kColumns) + (session_id ? "WHERE session_id = ?1 " : "") +
                          "ORDER BY session_id, step, leg DESC";
  Statement select(db_.get(), sql);
  if (!select.prepared()) return failure("load transitions");
  if (session_id) select.bind(1, *session_id);
  std::vector<StoredTransition> rows;
  int rc = SQLITE_OK;
  while ((rc = select.step()) == SQLITE_ROW) {
    StoredTransition row;
    row.session_id = select.columnInt64(0);
    row.step = select.columnInt(1);
    row.leg = select.columnText(2) == "left" ? Leg::left : Leg::right;
    row.state_dim = select.columnInt(3);
    row.action_dim = select.columnInt(4);
    const std::string where = path_ + ": transitions of session " + std::to_string(row.session_id) +
                              ", step " + std::to_string(row.step) + " " + toString(row.leg);
    if (row.state_dim < 1 || row.state_dim > rl::kMaxStateDim || row.action_dim < 1 ||
        row.action_dim > rl::kMaxMuscles) {
      return Error{where + ": dimensions " + std::to_string(row.state_dim) + " / " +
                   std::to_string(row.action_dim) + " exceed this build's " +
                   std::to_string(rl::kMaxStateDim) + " / " + std::to_string(rl::kMaxMuscles)};
    }
    rl::LegTransition& t = row.transition;
    if (!readFloats(select, 5, row.state_dim, t.state.values.data()) ||
        !readFloats(select, 6, row.action_dim, t.action.data()) ||
        !readFloats(select, 8, row.state_dim, t.next_state.values.data())) {
      return Error{where + ": a state or action blob has the wrong size"};
    }
    // stored from a float, so the double converts back exactly
    t.reward = static_cast<float>(select.columnDouble(7));
    row.done = select.columnInt(9) != 0;
    rows.push_back(row);
  }
  if (rc != SQLITE_DONE) return failure("load transitions");
  return rows;
}

Result<std::vector<StoredEvaluation>> Store::evaluations(
    std::optional<RowId> pipeline_run_id) const {
  constexpr const char* kColumns =
      "SELECT id, created_at, pipeline_run_id, pattern_id, rider_id, session_id, duration_s, "
      "mean_rpm, sd_rpm FROM evaluations ";
  const std::string sql = std::string(kColumns) +
                          (pipeline_run_id ? "WHERE pipeline_run_id = ?1 " : "") + "ORDER BY id";
  Statement select(db_.get(), sql);
  if (!select.prepared()) return failure("load evaluations");
  if (pipeline_run_id) select.bind(1, *pipeline_run_id);
  std::vector<StoredEvaluation> rows;
  int rc = SQLITE_OK;
  while ((rc = select.step()) == SQLITE_ROW) {
    StoredEvaluation row;
    row.id = select.columnInt64(0);
    row.created_at = select.columnText(1);
    row.record.pipeline_run_id = select.columnOptionalInt64(2);
    row.record.pattern_id = select.columnInt64(3);
    row.record.rider_id = select.columnOptionalInt64(4);
    row.record.session_id = select.columnOptionalInt64(5);
    row.record.duration_s = select.columnDouble(6);
    row.record.mean_rpm = select.columnDouble(7);
    row.record.sd_rpm = select.columnDouble(8);
    rows.push_back(row);
  }
  if (rc != SQLITE_DONE) return failure("load evaluations");
  return rows;
}

}  // namespace fes::store
