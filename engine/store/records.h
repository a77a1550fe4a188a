#pragma once
// What the project database holds, as plain structs: one per table row written by the
// typed Store API (store.h). Units are in the field names; ids are SQLite row ids.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pattern/pattern.h"
#include "rl/cycling_env.h"
#include "session/recording.h"

namespace fes::store {

using RowId = std::int64_t;

// Where a pattern came from (patterns.origin).
enum class PatternOrigin { default_pattern, model_based, session_variant, fine_tuned, emg, manual };
const char* toString(PatternOrigin origin);  // "default", "model_based", ...
std::optional<PatternOrigin> patternOriginFromString(const std::string& text);

enum class TrainingKind { sac, cql };  // model-based SAC, offline CQL fine-tuning
const char* toString(TrainingKind kind);
std::optional<TrainingKind> trainingKindFromString(const std::string& text);

// An adjustment session (step 4, the ten varied patterns), an evaluation (step 6) or a
// ride of the start check (schema 6: the short rides from other crank angles after the
// evaluations, pipeline/start_check.h).
enum class SessionKind { adjustment, evaluation, start_check };
const char* toString(SessionKind kind);
std::optional<SessionKind> sessionKindFromString(const std::string& text);

enum class Leg { right, left };
const char* toString(Leg leg);

// How a customised model was built from a setup.
struct ModelRecord {
  RowId setup_id = 0;
  std::string options_json = "{}";  // the build options, as JSON
  std::string description;          // e.g. "18 muscles, rigid tendons, 2 stimulated groups"
};

// A rider as the user knows them: a name, and for a virtual cyclist the seed and preset
// that generate it. Never the virtual cyclist's hidden "true" parameters.
struct RiderRecord {
  std::string name;
  std::optional<std::int64_t> virtual_seed;  // empty: a real person
  std::string spec;                          // e.g. the virtual cyclist's preset name
};

// One run of the whole pipeline (headless or wizard): groups its training runs, sessions
// and evaluations.
struct PipelineRunRecord {
  std::string label;
  std::optional<std::int64_t> seed;
  std::optional<RowId> setup_id;
  std::string settings_json = "{}";
  std::optional<RowId> rider_id;  // schema 2: who rides it
};

struct StoredPipelineRun {
  RowId id = 0;
  std::string created_at;
  PipelineRunRecord record;
};

struct PatternRecord {
  Pattern pattern;
  PatternOrigin origin = PatternOrigin::manual;
  std::optional<RowId> parent_pattern_id;  // the pattern this one was made from
};

struct StoredPattern {
  RowId id = 0;
  std::string created_at;  // ISO-8601 UTC
  PatternRecord record;
};

struct TrainingRunRecord {
  TrainingKind kind = TrainingKind::sac;
  std::optional<RowId> pipeline_run_id, setup_id, model_id;
  std::optional<RowId> from_pattern_id;      // the pattern it started from (CQL)
  std::optional<RowId> produced_pattern_id;  // the pattern it produced
  std::string settings_json = "{}";
  std::string summary_json = "{}";
  std::vector<std::uint8_t> agent;  // serialised networks (rl/nn_serialize.h); may be empty
  double wall_s = 0.0;              // wall-clock duration of the run
  // schema 2: what continuing the training needs beyond `agent` (CQL: the whole CQL agent)
  std::vector<std::uint8_t> continuation;
};

// What a Recording does not say about its session.
struct SessionRecord {
  std::optional<RowId> pipeline_run_id;
  int ordinal = 1;  // 1.. within its pipeline run and kind
  RowId pattern_id = 0;
  RowId rider_id = 0;
  SessionKind kind = SessionKind::adjustment;
  double planned_s = 10.0;
  double start_crank_deg = 0.0;            // [0, 360)
  bool assisted = false;                   // an assisting push was used at the start
  std::optional<double> mean_rpm, sd_rpm;  // over the samples the caller counts
  // schema 4: "" for a ride that is its stage's output; else why it was cut short before
  // its stage completed (kept, never counted): one of kStoppedEarlyCauses
  std::string stopped_early;
};

// the causes schema 5 accepts for SessionRecord::stopped_early ("safety stop": the safety
// layer stopped it and the rig cleared the stop, schema 5; the others since schema 4)
inline constexpr const char* kStoppedEarlyCauses[] = {"SIGINT", "SIGTERM", "devices lost",
                                                      "emergency stop", "safety stop"};

struct StoredSession {
  RowId id = 0;
  std::string created_at;
  SessionRecord record;
  // label, pattern (read from patterns), sample period, samples and safety stop
  session::Recording recording;
};

// One leg's transition of one step, as stored (transitions table).
struct StoredTransition {
  RowId session_id = 0;
  int step = 0;  // position of the step among the session's stored steps, from 0
  Leg leg = Leg::right;
  int state_dim = 0, action_dim = 0;
  rl::LegTransition transition;  // entries past the dims are zero
  bool done = false;             // a terminal state (no bootstrap from next_state)
};

struct EvaluationRecord {
  std::optional<RowId> pipeline_run_id;
  RowId pattern_id = 0;
  std::optional<RowId> rider_id;    // empty: evaluated on the model in simulation
  std::optional<RowId> session_id;  // the session that measured it, if any
  double duration_s = 30.0;
  double mean_rpm = 0.0, sd_rpm = 0.0;
};

struct StoredEvaluation {
  RowId id = 0;
  std::string created_at;
  EvaluationRecord record;
};

// --- schema 2: the rider project (engine/project/) ---

// The project file's one identity row: whose project it is.
struct StoredProjectInfo {
  RowId id = 0;
  std::string created_at;
  std::string rider_name;
};

// A stage of a pipeline run that completed (and committed its outputs with this row).
struct StageCompletionRecord {
  RowId pipeline_run_id = 0;
  std::string stage;        // "measure", "model", "training", "session", "finetuning", ...
  int session_ordinal = 0;  // 1.. for "session", else 0
  double wall_s = 0.0;      // wall-clock duration of the stage
  std::string summary;      // one line, as the stage reported it
  // the main row it produced: model -> models, training and finetuning -> training_runs,
  // session -> sessions; evaluation and measure: none
  std::optional<RowId> output_id;
};

// What a rig said about itself after a session (SessionRig::describe and saveState).
struct RigSnapshot {
  std::string rig;                   // describe()
  std::optional<std::string> state;  // saveState(); nothing for a rig without one
};

struct StoredStageCompletion {
  RowId id = 0;
  std::string created_at;
  StageCompletionRecord record;
};

// A free-text note (the user's, the therapist's), optionally about a pattern or a run.
struct NoteRecord {
  std::string author;
  std::string text;
  std::optional<RowId> pattern_id, pipeline_run_id;
  std::optional<RowId> session_id;  // schema 3: the session it is about
};

struct StoredNote {
  RowId id = 0;
  std::string created_at;
  NoteRecord record;
};

// --- schema 3: the therapist's workspace ---

// A therapist's sign-off of a pattern: kept for ever; a revocation only adds who and when.
struct ApprovalRecord {
  RowId pattern_id = 0;
  std::string therapist;
  std::string note;
  std::string checksum;     // FNV-1a-64 of the pattern's stored pattern_json, 16 hex digits
  std::string approved_at;  // ISO-8601 UTC; empty: now (set by SQLite)
};

struct StoredApproval {
  RowId id = 0;
  std::string created_at;
  ApprovalRecord record;
  std::optional<std::string> revoked_at, revoked_by;
  std::string revoke_note;
  [[nodiscard]] bool active() const { return !revoked_at.has_value(); }
};

// A therapist's edit: its patterns row (origin manual, parent = the edited pattern) and
// who made it with which stimulation settings (engine/approval/stimulation_settings.h JSON).
struct PatternEditRecord {
  RowId pattern_id = 0;
  std::string therapist;
  std::string stimulation_json = "{}";
};

}  // namespace fes::store
