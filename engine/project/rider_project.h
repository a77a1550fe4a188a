#pragma once
// A rider project: one SQLite database (the project store, engine/store/SCHEMA.md) per
// rider, holding everything the method produced for them, as stages a person goes through
// over minutes or days (DESIGN.md, "The method runs as stages over a rider project").
//
// A project has one rider (name, how the rig is ridden) and any number of method runs
// (pipeline_runs rows). Each run goes through the stages of stages.h; a stage commits its
// outputs in one transaction when it completes, so a crash or a closed window loses at most
// the stage in progress. History accumulates: a new run (a second training, a second block
// of sessions) is added beside the old ones, never over them.
//
// Threads: a RiderProject is one connection. The wizard's worker thread and its GUI thread
// each open their own (WAL lets the GUI read while the worker commits).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "pipeline/pipeline.h"
#include "setup/setup.h"
#include "store/store.h"

namespace fes::project {

// Where a run stands: the next stage to do (StageId::done when all are).
enum class StageId { measure, model, training, session, finetuning, evaluation, done };
const char* toString(StageId stage);  // "measure", "model", "training", "session", ...

struct NextStage {
  StageId stage = StageId::measure;
  int session_ordinal = 0;  // 1..10 when stage == session, else 0
  bool operator==(const NextStage&) const = default;
};

// The method's settings of one run, stored with it (pipeline_runs.settings_json), so a
// resumed run goes on exactly as it began. Callbacks and the cancel flag are not settings:
// they come with each stage call (StageContext).
struct RunSettings {
  pipeline::PipelineOptions options;  // progress / cancel are ignored
  std::string rig_spec = "typical";   // virtual cyclist profile or seed; "device:<name>" later
  std::string label = "wizard";       // "headless", "wizard"
  // Schema 3: the therapist-approved pattern the run's sessions vary instead of the run's
  // model-based one (engine/approval/approval.h); set when the run starts, from the
  // project's active approval, and kept with the run. Empty: the model-based pattern.
  std::optional<store::RowId> base_pattern_id, base_approval_id;
};

// The rider as the wizard's Welcome page lists them.
struct ProjectSummary {
  std::string path;
  std::string rider_name;
  std::string created_at, last_activity_at;  // ISO-8601 UTC
  NextStage next;                            // of the newest run (measure when none)
  int runs = 0;
  int sessions_done = 0;  // adjustment sessions of the newest run
};

class RiderProject {
 public:
  // A new project file for this rider; refuses an existing file.
  [[nodiscard]] static Result<RiderProject> create(const std::string& path,
                                                   const std::string& rider_name);
  // An existing project (upgraded to the current schema); refuses a missing file.
  [[nodiscard]] static Result<RiderProject> open(const std::string& path);
  // open() when the file exists, else create() with this name.
  [[nodiscard]] static Result<RiderProject> openOrCreate(const std::string& path,
                                                         const std::string& rider_name);

  [[nodiscard]] const std::string& path() const;
  [[nodiscard]] store::Store& store() { return store_; }
  [[nodiscard]] const store::Store& store() const { return store_; }

  [[nodiscard]] Result<ProjectSummary> summary() const;
  [[nodiscard]] Result<std::string> riderName() const;

  // The newest run, or nothing when the project has none yet.
  [[nodiscard]] Result<std::optional<store::RowId>> currentRun() const;
  // Starts a new run with these settings and the given setup (the measure stage's
  // output); the earlier runs stay. Errors: invalid setup or options (their messages).
  [[nodiscard]] Result<store::RowId> startRun(const Setup& setup, const RunSettings& settings);
  [[nodiscard]] Result<RunSettings> runSettings(store::RowId run) const;
  // Changes a run's settings while no completed stage has used a changed field, in one
  // transaction (the run's settings_json and seed, and its rider row when the rig
  // changes). A field is fixed once its stage has completed (settingFixedBy in
  // run_settings_json.h): muscles, beta, seed and the training options by training; the
  // rig, stimulation, plan, session and transition options by session 1; the fine-tuning
  // options by fine-tuning; the evaluation options by the evaluation; the approved base
  // when the run starts; the label never. True when something changed, false when the
  // settings are the run's already. Errors: invalid options (their message), or the first
  // changed field that is fixed, why, and its two values ("muscles cannot change any more:
  // training of run 3 has completed (muscles: 2 in the project, 3 given); start a new
  // run"). A stage running meanwhile on another connection is not seen: change settings
  // only between stages (the wizard refuses while its worker is busy).
  [[nodiscard]] Result<bool> updateRunSettings(store::RowId run, const RunSettings& settings);
  [[nodiscard]] Result<Setup> runSetup(store::RowId run) const;

  // Free-text notes (the user's, the therapist's), kept with the project.
  [[nodiscard]] Result<store::RowId> addNote(const std::string& author, const std::string& text,
                                             std::optional<store::RowId> pattern_id = {});

 private:
  explicit RiderProject(store::Store store) : store_(std::move(store)) {}
  store::Store store_;
};

// Lists the projects (*.fescycle) in a folder, newest activity first; unreadable files are
// skipped with their error in `problems` when given.
std::vector<ProjectSummary> listProjects(const std::string& folder,
                                         std::vector<std::string>* problems = nullptr);

// The file name a new project for this rider gets in `folder` (name sanitised, unique).
std::string newProjectPath(const std::string& folder, const std::string& rider_name);

}  // namespace fes::project
