#include "store/schema.h"

namespace fes::store {

namespace {

// created_at of every top-level row: ISO-8601 UTC with milliseconds, set by SQLite.
#define FES_CREATED_AT "created_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))"

// Version 1: the initial schema. Child rows of a session (samples, transitions) are keyed
// by (session_id, position) WITHOUT ROWID so a session's rows are stored together and
// the primary key doubles as the foreign-key index.
constexpr std::string_view kVersion1 = R"sql(
CREATE TABLE schema_migrations (
  version INTEGER PRIMARY KEY,
  description TEXT NOT NULL,
  applied_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE setups (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  name TEXT NOT NULL,
  setup_json TEXT NOT NULL CHECK (json_valid(setup_json))
);

CREATE TABLE models (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  setup_id INTEGER NOT NULL REFERENCES setups(id),
  options_json TEXT NOT NULL CHECK (json_valid(options_json)),
  description TEXT NOT NULL DEFAULT ''
);
CREATE INDEX models_setup_id ON models(setup_id);

CREATE TABLE riders (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  name TEXT NOT NULL,
  virtual_seed INTEGER,
  spec TEXT NOT NULL DEFAULT ''
);

CREATE TABLE pipeline_runs (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  label TEXT NOT NULL DEFAULT '',
  seed INTEGER,
  setup_id INTEGER REFERENCES setups(id),
  settings_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(settings_json))
);
CREATE INDEX pipeline_runs_setup_id ON pipeline_runs(setup_id);

CREATE TABLE patterns (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  name TEXT NOT NULL,
  origin TEXT NOT NULL CHECK (origin IN
    ('default', 'model_based', 'session_variant', 'fine_tuned', 'emg', 'manual')),
  parent_pattern_id INTEGER REFERENCES patterns(id),
  pattern_json TEXT NOT NULL CHECK (json_valid(pattern_json))
);
CREATE INDEX patterns_parent_pattern_id ON patterns(parent_pattern_id);

CREATE TABLE training_runs (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  kind TEXT NOT NULL CHECK (kind IN ('sac', 'cql')),
  pipeline_run_id INTEGER REFERENCES pipeline_runs(id),
  setup_id INTEGER REFERENCES setups(id),
  model_id INTEGER REFERENCES models(id),
  from_pattern_id INTEGER REFERENCES patterns(id),
  produced_pattern_id INTEGER REFERENCES patterns(id),
  settings_json TEXT NOT NULL CHECK (json_valid(settings_json)),
  summary_json TEXT NOT NULL CHECK (json_valid(summary_json)),
  agent BLOB,
  wall_s REAL NOT NULL CHECK (wall_s >= 0)
);
CREATE INDEX training_runs_pipeline_run_id ON training_runs(pipeline_run_id);
CREATE INDEX training_runs_setup_id ON training_runs(setup_id);
CREATE INDEX training_runs_model_id ON training_runs(model_id);
CREATE INDEX training_runs_from_pattern_id ON training_runs(from_pattern_id);
CREATE INDEX training_runs_produced_pattern_id ON training_runs(produced_pattern_id);

CREATE TABLE sessions (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  pipeline_run_id INTEGER REFERENCES pipeline_runs(id),
  ordinal INTEGER NOT NULL CHECK (ordinal >= 1),
  label TEXT NOT NULL DEFAULT '',
  pattern_id INTEGER NOT NULL REFERENCES patterns(id),
  rider_id INTEGER NOT NULL REFERENCES riders(id),
  kind TEXT NOT NULL CHECK (kind IN ('adjustment', 'evaluation')),
  planned_s REAL NOT NULL CHECK (planned_s > 0),
  start_crank_deg REAL NOT NULL CHECK (start_crank_deg >= 0 AND start_crank_deg < 360),
  sample_period_s REAL NOT NULL CHECK (sample_period_s > 0),
  assisted INTEGER NOT NULL CHECK (assisted IN (0, 1)),
  mean_rpm REAL,
  sd_rpm REAL CHECK (sd_rpm >= 0),
  stopped_by_safety INTEGER NOT NULL CHECK (stopped_by_safety IN (0, 1)),
  stop_reason TEXT NOT NULL DEFAULT ''
);
CREATE INDEX sessions_pipeline_run_id ON sessions(pipeline_run_id);
CREATE INDEX sessions_pattern_id ON sessions(pattern_id);
CREATE INDEX sessions_rider_id ON sessions(rider_id);

CREATE TABLE session_samples (
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  sample_index INTEGER NOT NULL CHECK (sample_index >= 0),
  time_s REAL NOT NULL CHECK (time_s >= 0),
  crank_angle_deg REAL NOT NULL CHECK (crank_angle_deg >= 0 AND crank_angle_deg < 360),
  cadence_rpm REAL NOT NULL,
  stim_quadriceps_right REAL NOT NULL CHECK (stim_quadriceps_right BETWEEN 0 AND 1),
  stim_hamstrings_right REAL NOT NULL CHECK (stim_hamstrings_right BETWEEN 0 AND 1),
  stim_gluteus_maximus_right REAL NOT NULL CHECK (stim_gluteus_maximus_right BETWEEN 0 AND 1),
  stim_quadriceps_left REAL NOT NULL CHECK (stim_quadriceps_left BETWEEN 0 AND 1),
  stim_hamstrings_left REAL NOT NULL CHECK (stim_hamstrings_left BETWEEN 0 AND 1),
  stim_gluteus_maximus_left REAL NOT NULL CHECK (stim_gluteus_maximus_left BETWEEN 0 AND 1),
  assisted INTEGER NOT NULL CHECK (assisted IN (0, 1)),
  start_up INTEGER NOT NULL CHECK (start_up IN (0, 1)),
  PRIMARY KEY (session_id, sample_index)
) WITHOUT ROWID;

CREATE TABLE transitions (
  session_id INTEGER NOT NULL REFERENCES sessions(id) ON DELETE CASCADE,
  step INTEGER NOT NULL CHECK (step >= 0),
  leg TEXT NOT NULL CHECK (leg IN ('right', 'left')),
  state_dim INTEGER NOT NULL CHECK (state_dim BETWEEN 1 AND 16),
  action_dim INTEGER NOT NULL CHECK (action_dim BETWEEN 1 AND 16),
  state BLOB NOT NULL CHECK (length(state) = 4 * state_dim),
  action BLOB NOT NULL CHECK (length(action) = 4 * action_dim),
  reward REAL NOT NULL,
  next_state BLOB NOT NULL CHECK (length(next_state) = 4 * state_dim),
  done INTEGER NOT NULL CHECK (done IN (0, 1)),
  PRIMARY KEY (session_id, step, leg)
) WITHOUT ROWID;

CREATE TABLE evaluations (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  pipeline_run_id INTEGER REFERENCES pipeline_runs(id),
  pattern_id INTEGER NOT NULL REFERENCES patterns(id),
  rider_id INTEGER REFERENCES riders(id),
  session_id INTEGER REFERENCES sessions(id),
  duration_s REAL NOT NULL CHECK (duration_s > 0),
  mean_rpm REAL NOT NULL,
  sd_rpm REAL NOT NULL CHECK (sd_rpm >= 0)
);
CREATE INDEX evaluations_pipeline_run_id ON evaluations(pipeline_run_id);
CREATE INDEX evaluations_pattern_id ON evaluations(pattern_id);
CREATE INDEX evaluations_rider_id ON evaluations(rider_id);
CREATE INDEX evaluations_session_id ON evaluations(session_id);

PRAGMA application_id = 1178948419;
)sql";

// Version 2: the rider project (engine/project/). A project's identity row; which stages
// of a run completed (one row per stage, session ordinal and run, written in the stage's
// own transaction, so nextStage() reads where to resume); the rig's state after each
// session (a resumed run rides on as if never stopped); notes; and on pipeline_runs the
// rider of the run, on training_runs what continuing a training needs.
constexpr std::string_view kVersion2 = R"sql(
CREATE TABLE projects (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  rider_name TEXT NOT NULL
);

ALTER TABLE pipeline_runs ADD COLUMN rider_id INTEGER REFERENCES riders(id);
CREATE INDEX pipeline_runs_rider_id ON pipeline_runs(rider_id);

ALTER TABLE training_runs ADD COLUMN continuation BLOB;

CREATE TABLE stage_completions (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  pipeline_run_id INTEGER NOT NULL REFERENCES pipeline_runs(id),
  stage TEXT NOT NULL CHECK (stage IN
    ('measure', 'model', 'training', 'session', 'finetuning', 'evaluation')),
  session_ordinal INTEGER NOT NULL DEFAULT 0 CHECK (session_ordinal >= 0),
  wall_s REAL NOT NULL CHECK (wall_s >= 0),
  summary TEXT NOT NULL DEFAULT '',
  output_id INTEGER,
  UNIQUE (pipeline_run_id, stage, session_ordinal)
);

CREATE TABLE rig_snapshots (
  session_id INTEGER PRIMARY KEY REFERENCES sessions(id) ON DELETE CASCADE,
  )sql" FES_CREATED_AT R"sql(,
  rig TEXT NOT NULL DEFAULT '',
  state TEXT
);

CREATE TABLE notes (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  author TEXT NOT NULL DEFAULT '',
  text TEXT NOT NULL,
  pattern_id INTEGER REFERENCES patterns(id),
  pipeline_run_id INTEGER REFERENCES pipeline_runs(id)
);
CREATE INDEX notes_pattern_id ON notes(pattern_id);
CREATE INDEX notes_pipeline_run_id ON notes(pipeline_run_id);
)sql";

// Version 3: the therapist's workspace (ui/therapist/, engine/approval/). Approvals of a
// pattern (who, when, a note and the FNV-1a-64 checksum of the approved pattern_json) that
// are never deleted: a revocation fills revoked_at / revoked_by and nothing else may change;
// at most one approval is active (not revoked) at a time. The therapist's edits: a patterns
// row (origin 'manual', parent = the edited pattern; the origin CHECK of version 1 cannot be
// widened without rebuilding a referenced table) with a pattern_edits row naming the
// therapist and the stimulation settings (per channel current, pulse width, frequency;
// per muscle edge ramp) chosen within the safety limits. Notes may name a session.
constexpr std::string_view kVersion3 = R"sql(
CREATE TABLE pattern_approvals (
  id INTEGER PRIMARY KEY,
  )sql" FES_CREATED_AT R"sql(,
  pattern_id INTEGER NOT NULL REFERENCES patterns(id),
  therapist TEXT NOT NULL CHECK (length(trim(therapist)) > 0),
  approved_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  note TEXT NOT NULL DEFAULT '',
  checksum TEXT NOT NULL CHECK (length(checksum) = 16),
  revoked_at TEXT,
  revoked_by TEXT,
  revoke_note TEXT NOT NULL DEFAULT '',
  CHECK ((revoked_at IS NULL) = (revoked_by IS NULL))
);
CREATE INDEX pattern_approvals_pattern_id ON pattern_approvals(pattern_id);
CREATE UNIQUE INDEX pattern_approvals_one_active ON pattern_approvals(revoked_at IS NULL)
  WHERE revoked_at IS NULL;
CREATE TRIGGER pattern_approvals_kept BEFORE DELETE ON pattern_approvals
BEGIN
  SELECT RAISE(ABORT, 'pattern approvals are history: revoke, never delete');
END;
CREATE TRIGGER pattern_approvals_revoke_only BEFORE UPDATE ON pattern_approvals
WHEN OLD.revoked_at IS NOT NULL OR NEW.id IS NOT OLD.id OR NEW.pattern_id IS NOT OLD.pattern_id
  OR NEW.therapist IS NOT OLD.therapist OR NEW.approved_at IS NOT OLD.approved_at
  OR NEW.note IS NOT OLD.note OR NEW.checksum IS NOT OLD.checksum
  OR NEW.created_at IS NOT OLD.created_at
BEGIN
  SELECT RAISE(ABORT, 'a pattern approval can only be revoked, once');
END;

CREATE TABLE pattern_edits (
  pattern_id INTEGER PRIMARY KEY REFERENCES patterns(id),
  )sql" FES_CREATED_AT R"sql(,
  therapist TEXT NOT NULL DEFAULT '',
  stimulation_json TEXT NOT NULL DEFAULT '{}' CHECK (json_valid(stimulation_json))
);

ALTER TABLE notes ADD COLUMN session_id INTEGER REFERENCES sessions(id);
CREATE INDEX notes_session_id ON notes(session_id);
)sql";

// Version 4: a session cut short before its stage completed (a signal, the rig's devices
// lost, an emergency stop that ends the run) is kept with what was ridden until then and
// why: stopped_early names the cause ('' for a ride that is its stage's output). Such a row
// has no stage completion, so it is not one of the run's sessions (a rerun rides that
// session again) and fine-tuning never reads it; the session history lists it.
constexpr std::string_view kVersion4 = R"sql(
ALTER TABLE sessions ADD COLUMN stopped_early TEXT NOT NULL DEFAULT '' CHECK (stopped_early IN
  ('', 'SIGINT', 'SIGTERM', 'devices lost', 'emergency stop'));
)sql";

// Version 5: a session the safety layer stopped for a fault the rig could clear (stale
// crank data, a controller lapse) is kept as stopped early too, cause 'safety stop',
// and ridden again; before, it counted as one of the run's sessions. SQLite cannot ALTER a
// CHECK: this widens the IN list of version 4 in place by SQLite's documented procedure for
// loosening a constraint ("Making Other Kinds Of Table Schema Changes", lang_altertable):
// every stored row still satisfies it, so no table is rebuilt (a rebuild of `sessions`,
// which other tables reference, cannot run with foreign keys on inside one transaction).
// writable_schema = RESET reloads this connection's schema; the index (the stopped-early
// rows of a run's session, what the history reads) is DDL, so it also
// bumps the schema cookie and every other open connection reloads the widened CHECK.
constexpr std::string_view kVersion5 = R"sql(
PRAGMA writable_schema = ON;
UPDATE sqlite_schema
   SET sql = replace(sql, '''emergency stop''))', '''emergency stop'', ''safety stop''))')
 WHERE type = 'table' AND name = 'sessions';
PRAGMA writable_schema = OFF;
PRAGMA writable_schema = RESET;
CREATE INDEX sessions_stopped_early ON sessions(pipeline_run_id, ordinal)
  WHERE stopped_early <> '';
)sql";

// Version 6: the start check's rides (pipeline/start_check.h) are sessions of their own
// kind, 'start_check': short rides of the model-based and the fine-tuned pattern from the
// crank angles the evaluation does not start from, kept with their samples so the
// therapist sees why a fine-tuned pattern was or was not recommended. They are no
// evaluations (no evaluations row): the dials and the report's cadence are the 30-s rides'.
// Widened in place as version 5 did (every stored row satisfies the wider CHECK); the
// index (a run's sessions by kind, what loadRunResult reads the check from) bumps the
// schema cookie so other open connections reload it.
constexpr std::string_view kVersion6 = R"sql(
PRAGMA writable_schema = ON;
UPDATE sqlite_schema
   SET sql = replace(sql, 'kind IN (''adjustment'', ''evaluation''))',
                     'kind IN (''adjustment'', ''evaluation'', ''start_check''))')
 WHERE type = 'table' AND name = 'sessions';
PRAGMA writable_schema = OFF;
PRAGMA writable_schema = RESET;
CREATE INDEX sessions_kind ON sessions(pipeline_run_id, kind);
)sql";

#undef FES_CREATED_AT

}  // namespace

const std::vector<Migration>& migrations() {
  static const std::vector<Migration> all = {
      {1,
       "initial schema: setups, models, riders, pipeline runs, patterns, training runs, "
       "sessions with samples and transitions, evaluations",
       kVersion1},
      {2,
       "rider project: projects, stage completions, rig snapshots, notes; the rider of a "
       "pipeline run; training continuation",
       kVersion2},
      {3,
       "therapist's workspace: pattern approvals (kept, revocable), therapist edits with their "
       "stimulation settings, notes about a session",
       kVersion3},
      {4,
       "sessions stopped early (a signal, the devices lost, an emergency stop) kept with their "
       "cause, not counted as the run's sessions",
       kVersion4},
      {5,
       "sessions stopped by the safety layer with a stop the rig cleared kept as stopped early "
       "(cause 'safety stop') and ridden again, not counted as the run's sessions",
       kVersion5},
      {6, "the start check's rides kept as sessions of kind 'start_check' (not evaluations)",
       kVersion6},
  };
  return all;
}

const std::vector<std::string_view>& tableNames() {
  static const std::vector<std::string_view> names = {"setups",
                                                      "models",
                                                      "riders",
                                                      "pipeline_runs",
                                                      "patterns",
                                                      "training_runs",
                                                      "sessions",
                                                      "session_samples",
                                                      "transitions",
                                                      "evaluations",
                                                      "projects",
                                                      "stage_completions",
                                                      "rig_snapshots",
                                                      "notes",
                                                      "pattern_approvals",
                                                      "pattern_edits",
                                                      "schema_migrations"};
  return names;
}

}  // namespace fes::store
