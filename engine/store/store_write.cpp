// The typed inserts. Single-row inserts are atomic by themselves; multi-row writes run
// in one transaction that rolls back on the first failing row.
#include <sqlite3.h>

#include <array>

#include "core/json_input.h"
#include "store/float_blob.h"
#include "store/sqlite_statement.h"
#include "store/store.h"

namespace fes::store {

using detail::Statement;

namespace {

constexpr const char* kInsertSetup = "INSERT INTO setups (name, setup_json) VALUES (?1, ?2)";
constexpr const char* kInsertModel =
    "INSERT INTO models (setup_id, options_json, description) VALUES (?1, ?2, ?3)";
constexpr const char* kInsertRider =
    "INSERT INTO riders (name, virtual_seed, spec) VALUES (?1, ?2, ?3)";
constexpr const char* kInsertPipelineRun =
    "INSERT INTO pipeline_runs (label, seed, setup_id, settings_json, rider_id) "
    "VALUES (?1, ?2, ?3, ?4, ?5)";
constexpr const char* kInsertPattern =
    "INSERT INTO patterns (name, origin, parent_pattern_id, pattern_json) VALUES (?1, ?2, ?3, ?4)";
constexpr const char* kInsertTrainingRun =
    "INSERT INTO training_runs (kind, pipeline_run_id, setup_id, model_id, from_pattern_id, "
    "produced_pattern_id, settings_json, summary_json, agent, wall_s, continuation) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)";
constexpr const char* kInsertSession =
    "INSERT INTO sessions (pipeline_run_id, ordinal, label, pattern_id, rider_id, kind, "
    "planned_s, start_crank_deg, sample_period_s, assisted, mean_rpm, sd_rpm, "
    "stopped_by_safety, stop_reason, stopped_early) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15)";
constexpr const char* kInsertSample =
    "INSERT INTO session_samples (session_id, sample_index, time_s, crank_angle_deg, "
    "cadence_rpm, stim_quadriceps_right, stim_hamstrings_right, stim_gluteus_maximus_right, "
    "stim_quadriceps_left, stim_hamstrings_left, stim_gluteus_maximus_left, assisted, start_up) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)";
constexpr const char* kInsertTransition =
    "INSERT INTO transitions (session_id, step, leg, state_dim, action_dim, state, action, "
    "reward, next_state, done) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)";
constexpr const char* kInsertEvaluation =
    "INSERT INTO evaluations (pipeline_run_id, pattern_id, rider_id, session_id, duration_s, "
    "mean_rpm, sd_rpm) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)";

std::string idOrNone(const std::optional<RowId>& id) {
  return id ? std::to_string(*id) : std::string("none");
}

// the stimulation columns' order: right quadriceps, hamstrings, gluteus maximus, then left
static_assert(kMuscleGroupCount == 3, "session_samples has 3 stimulation columns per leg");

}  // namespace

Result<RowId> Store::insertSetup(const Setup& setup) {
  if (std::string invalid = validateSetup(setup, path_ + ": insertSetup"); !invalid.empty()) {
    return Error{invalid};
  }
  Statement insert(db_.get(), kInsertSetup);
  if (!insert.prepared()) return failure("insert setup");
  insert.bind(1, setup.name);
  insert.bind(2, toJson(setup));
  if (insert.step() != SQLITE_DONE) return failure("insert setup \"" + setup.name + "\"");
  return sqlite3_last_insert_rowid(db_.get());
}

Result<RowId> Store::insertModel(const ModelRecord& model) {
  Statement insert(db_.get(), kInsertModel);
  if (!insert.prepared()) return failure("insert model");
  insert.bind(1, model.setup_id);
  insert.bind(2, model.options_json);
  insert.bind(3, model.description);
  if (insert.step() != SQLITE_DONE) {
    return failure("insert model of setup " + std::to_string(model.setup_id));
  }
  return sqlite3_last_insert_rowid(db_.get());
}

Result<RowId> Store::insertRider(const RiderRecord& rider) {
  Statement insert(db_.get(), kInsertRider);
  if (!insert.prepared()) return failure("insert rider");
  insert.bind(1, rider.name);
  insert.bind(2, rider.virtual_seed);
  insert.bind(3, rider.spec);
  if (insert.step() != SQLITE_DONE) return failure("insert rider \"" + rider.name + "\"");
  return sqlite3_last_insert_rowid(db_.get());
}

Result<RowId> Store::insertPipelineRun(const PipelineRunRecord& run) {
  Statement insert(db_.get(), kInsertPipelineRun);
  if (!insert.prepared()) return failure("insert pipeline run");
  insert.bind(1, run.label);
  insert.bind(2, run.seed);
  insert.bind(3, run.setup_id);
  insert.bind(4, run.settings_json);
  insert.bind(5, run.rider_id);
  if (insert.step() != SQLITE_DONE) return failure("insert pipeline run \"" + run.label + "\"");
  return sqlite3_last_insert_rowid(db_.get());
}

Result<RowId> Store::insertPattern(const PatternRecord& record) {
  const Pattern& pattern = record.pattern;
  if (std::string invalid = validatePattern(pattern, path_ + ": insertPattern"); !invalid.empty()) {
    return Error{invalid};
  }
  Statement insert(db_.get(), kInsertPattern);
  if (!insert.prepared()) return failure("insert pattern");
  insert.bind(1, pattern.name);
  insert.bind(2, toString(record.origin));
  insert.bind(3, record.parent_pattern_id);
  insert.bind(4, toJson(pattern));
  if (insert.step() != SQLITE_DONE)
    return failure("insert pattern \"" + pattern.name + "\" (parent " +
                   idOrNone(record.parent_pattern_id) + ")");
  return sqlite3_last_insert_rowid(db_.get());
}

Result<RowId> Store::insertTrainingRun(const TrainingRunRecord& run) {
  Statement insert(db_.get(), kInsertTrainingRun);
  if (!insert.prepared()) return failure("insert training run");
  insert.bind(1, toString(run.kind));
  insert.bind(2, run.pipeline_run_id);
  insert.bind(3, run.setup_id);
  insert.bind(4, run.model_id);
  insert.bind(5, run.from_pattern_id);
  insert.bind(6, run.produced_pattern_id);
  insert.bind(7, run.settings_json);
  insert.bind(8, run.summary_json);
  if (run.agent.size() >
      static_cast<std::size_t>(sqlite3_limit(db_.get(), SQLITE_LIMIT_LENGTH, -1))) {
    return Error{path_ + ": insert training run: agent of " + std::to_string(run.agent.size()) +
                 " bytes exceeds SQLite's length limit"};
  }
  const auto limit = static_cast<std::size_t>(sqlite3_limit(db_.get(), SQLITE_LIMIT_LENGTH, -1));
  if (run.continuation.size() > limit) {
    return Error{path_ + ": insert training run: continuation of " +
                 std::to_string(run.continuation.size()) + " bytes exceeds SQLite's length limit"};
  }
  insert.bindBlob(9, run.agent.data(), static_cast<int>(run.agent.size()));
  insert.bind(10, run.wall_s);
  if (run.continuation.empty()) {
    insert.bindNull(11);
  } else {
    insert.bindBlob(11, run.continuation.data(), static_cast<int>(run.continuation.size()));
  }
  if (insert.step() != SQLITE_DONE) {
    return failure(std::string("insert ") + toString(run.kind) + " training run (pipeline run " +
                   idOrNone(run.pipeline_run_id) + ", setup " + idOrNone(run.setup_id) +
                   ", model " + idOrNone(run.model_id) + ", patterns " +
                   idOrNone(run.from_pattern_id) + " -> " + idOrNone(run.produced_pattern_id) +
                   ")");
  }
  return sqlite3_last_insert_rowid(db_.get());
}

Result<RowId> Store::insertSession(const SessionRecord& record,
                                   const session::Recording& recording) {
  // SQLite does not say which key failed: name them all
  const std::string what =
      "insert session \"" + recording.session + "\" (pattern " + std::to_string(record.pattern_id) +
      ", rider " + std::to_string(record.rider_id) + ", pipeline run " +
      (record.pipeline_run_id ? std::to_string(*record.pipeline_run_id) : std::string("none")) +
      ")";
  detail::Transaction transaction(db_.get());
  if (!transaction.beginError().empty()) {
    return Error{path_ + ": " + what + ": " + transaction.beginError()};
  }
  Statement session(db_.get(), kInsertSession);
  if (!session.prepared()) return failure(what);
  session.bind(1, record.pipeline_run_id);
  session.bind(2, record.ordinal);
  session.bind(3, recording.session);
  session.bind(4, record.pattern_id);
  session.bind(5, record.rider_id);
  session.bind(6, toString(record.kind));
  session.bind(7, record.planned_s);
  session.bind(8, record.start_crank_deg);
  session.bind(9, recording.sample_period_s);
  session.bind(10, record.assisted);
  session.bind(11, record.mean_rpm);
  session.bind(12, record.sd_rpm);
  session.bind(13, recording.stopped_by_safety);
  session.bind(14, recording.stop_reason);
  session.bind(15, record.stopped_early);
  if (session.step() != SQLITE_DONE) return failure(what);
  const RowId session_id = sqlite3_last_insert_rowid(db_.get());

  Statement sample(db_.get(), kInsertSample);
  if (!sample.prepared()) return failure(what);
  const std::size_t count = recording.samples.size();
  for (std::size_t i = 0; i < count; ++i) {
    const session::RecordingSample& s = recording.samples[i];
    sample.reset();
    sample.bind(1, session_id);
    sample.bind(2, static_cast<std::int64_t>(i));
    sample.bind(3, s.time_s);
    sample.bind(4, s.crank_angle_deg);
    sample.bind(5, s.cadence_rpm);
    for (int g = 0; g < kMuscleGroupCount; ++g) {
      sample.bind(6 + g, s.stimulation_right[static_cast<std::size_t>(g)]);
      sample.bind(6 + kMuscleGroupCount + g, s.stimulation_left[static_cast<std::size_t>(g)]);
    }
    sample.bind(12, s.assisted);
    sample.bind(13, s.start_up);
    if (sample.step() != SQLITE_DONE) {
      return failure(what + ": sample " + std::to_string(i) + " of " + std::to_string(count) +
                     " (t = " + json_input::formatNumber(s.time_s) + " s); nothing was stored");
    }
  }
  if (std::string error = transaction.commit(); !error.empty()) {
    return Error{path_ + ": " + what + ": commit: " + error};
  }
  return session_id;
}

Result<int> Store::insertTransitions(RowId session_id,
                                     const std::vector<rl::LegTransition>& transitions,
                                     int state_dim, int action_dim, bool last_step_terminal) {
  const std::string what = "insert transitions of session " + std::to_string(session_id);
  if (state_dim < 1 || state_dim > rl::kMaxStateDim) {
    return Error{path_ + ": " + what + ": state_dim = " + std::to_string(state_dim) +
                 " is outside [1, " + std::to_string(rl::kMaxStateDim) + "]"};
  }
  if (action_dim < 1 || action_dim > rl::kMaxMuscles) {
    return Error{path_ + ": " + what + ": action_dim = " + std::to_string(action_dim) +
                 " is outside [1, " + std::to_string(rl::kMaxMuscles) + "]"};
  }
  if (transitions.size() % 2 != 0) {
    return Error{path_ + ": " + what + ": " + std::to_string(transitions.size()) +
                 " transitions is odd; expected a right and a left transition per step"};
  }
  detail::Transaction transaction(db_.get());
  if (!transaction.beginError().empty()) {
    return Error{path_ + ": " + what + ": " + transaction.beginError()};
  }
  Statement insert(db_.get(), kInsertTransition);
  if (!insert.prepared()) return failure(what);
  std::array<unsigned char, 4 * rl::kMaxStateDim> state{}, next_state{};
  std::array<unsigned char, 4 * rl::kMaxMuscles> action{};
  const std::size_t count = transitions.size();
  for (std::size_t i = 0; i < count; ++i) {
    const rl::LegTransition& t = transitions[i];
    const bool last_step = i + 2 >= count;
    detail::encodeFloats(t.state.values.data(), state_dim, state.data());
    detail::encodeFloats(t.action.data(), action_dim, action.data());
    detail::encodeFloats(t.next_state.values.data(), state_dim, next_state.data());
    insert.reset();
    insert.bind(1, session_id);
    insert.bind(2, static_cast<std::int64_t>(i / 2));
    insert.bind(3, toString(i % 2 == 0 ? Leg::right : Leg::left));
    insert.bind(4, state_dim);
    insert.bind(5, action_dim);
    insert.bindBlob(6, state.data(), 4 * state_dim);
    insert.bindBlob(7, action.data(), 4 * action_dim);
    insert.bind(8, static_cast<double>(t.reward));
    insert.bindBlob(9, next_state.data(), 4 * state_dim);
    insert.bind(10, last_step_terminal && last_step);
    if (insert.step() != SQLITE_DONE) {
      return failure(what + ": transition " + std::to_string(i) + " of " + std::to_string(count) +
                     " (step " + std::to_string(i / 2) + ", " + (i % 2 == 0 ? "right" : "left") +
                     " leg); nothing was stored");
    }
  }
  if (std::string error = transaction.commit(); !error.empty()) {
    return Error{path_ + ": " + what + ": commit: " + error};
  }
  return static_cast<int>(count);
}

Result<RowId> Store::insertEvaluation(const EvaluationRecord& evaluation) {
  Statement insert(db_.get(), kInsertEvaluation);
  if (!insert.prepared()) return failure("insert evaluation");
  insert.bind(1, evaluation.pipeline_run_id);
  insert.bind(2, evaluation.pattern_id);
  insert.bind(3, evaluation.rider_id);
  insert.bind(4, evaluation.session_id);
  insert.bind(5, evaluation.duration_s);
  insert.bind(6, evaluation.mean_rpm);
  insert.bind(7, evaluation.sd_rpm);
  if (insert.step() != SQLITE_DONE) {
    return failure("insert evaluation (pattern " + std::to_string(evaluation.pattern_id) +
                   ", rider " + idOrNone(evaluation.rider_id) + ", session " +
                   idOrNone(evaluation.session_id) + ", pipeline run " +
                   idOrNone(evaluation.pipeline_run_id) + ")");
  }
  return sqlite3_last_insert_rowid(db_.get());
}

}  // namespace fes::store
