#include "project/rider_project.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "pipeline/pipeline.h"
#include "project/run_rows.h"
#include "project/run_settings_json.h"

namespace fes::project {

namespace fs = std::filesystem;

const char* toString(StageId stage) {
  switch (stage) {
    case StageId::measure:
      return "measure";
    case StageId::model:
      return "model";
    case StageId::training:
      return "training";
    case StageId::session:
      return "session";
    case StageId::finetuning:
      return "finetuning";
    case StageId::evaluation:
      return "evaluation";
    case StageId::done:
      return "done";
  }
  return "?";
}

namespace {

// The riders row of a run on this rig: a virtual cyclist's seed when the spec is one
store::RiderRecord riderRecord(const std::string& name, const std::string& spec) {
  store::RiderRecord rider{name, std::nullopt, spec};
  if (!spec.empty() && spec.size() < 19 && std::all_of(spec.begin(), spec.end(), [](char c) {
        return std::isdigit(static_cast<unsigned char>(c)) != 0;
      })) {
    rider.virtual_seed = std::stoll(spec);
  }
  return rider;
}

// Whether the stage that fixes a setting has completed in this run
bool completed(const detail::RunRows& rows, StageId stage) {
  switch (stage) {
    case StageId::measure:
      return true;  // a run exists once measured: its start is done
    case StageId::model:
      return rows.model_id.has_value();
    case StageId::training:
      return rows.sac_id.has_value();
    case StageId::session:
      return !rows.sessions.empty();
    case StageId::finetuning:
      return rows.cql_id.has_value();
    case StageId::evaluation:
      return rows.evaluated;
    case StageId::done:
      return false;
  }
  return true;
}

std::string whyFixed(StageId stage, store::RowId run) {
  const std::string of_run = " of run " + std::to_string(run);
  switch (stage) {
    case StageId::measure:
      return "it was set when run " + std::to_string(run) + " started";
    case StageId::session:
      return "session 1" + of_run + " has been ridden with it";
    case StageId::finetuning:
      return "fine-tuning" + of_run + " has completed";
    default:
      return std::string(toString(stage)) + of_run + " has completed";
  }
}

}  // namespace

Result<RiderProject> RiderProject::create(const std::string& path, const std::string& rider_name) {
  std::error_code ec;
  if (fs::exists(path, ec)) {
    return Error{path + ": a file of that name exists already; open it instead"};
  }
  auto opened = store::Store::open(path);
  if (!opened) return Error{opened.error()};
  RiderProject project(std::move(opened).value());
  if (auto id = project.store_.insertProjectInfo(rider_name); !id) return Error{id.error()};
  return project;
}

Result<RiderProject> RiderProject::open(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return Error{path + ": is a directory, not a project file"};
  if (!fs::is_regular_file(path, ec)) return Error{path + ": no such project file"};
  // an empty file would become a new project: it is refused, never overwritten
  if (fs::file_size(path, ec) == 0 && !ec) {
    return Error{path +
                 ": is empty (0 bytes), not a FES Cycle project database; the file was "
                 "not changed"};
  }
  auto opened = store::Store::open(path);
  if (!opened) return Error{opened.error()};
  return RiderProject(std::move(opened).value());
}

Result<RiderProject> RiderProject::openOrCreate(const std::string& path,
                                                const std::string& rider_name) {
  std::error_code ec;
  return fs::exists(path, ec) ? open(path) : create(path, rider_name);
}

const std::string& RiderProject::path() const { return store_.path(); }

Result<std::string> RiderProject::riderName() const {
  auto info = store_.projectInfo();
  if (!info) return Error{info.error()};
  // a database written before schema 2 has no identity row: its file name stands in
  return info.value() ? info.value()->rider_name : fs::path(path()).stem().string();
}

Result<ProjectSummary> RiderProject::summary() const {
  ProjectSummary s;
  s.path = path();
  auto info = store_.projectInfo();
  if (!info) return Error{info.error()};
  auto name = riderName();
  if (!name) return Error{name.error()};
  s.rider_name = name.value();
  if (info.value()) s.created_at = info.value()->created_at;
  auto last = store_.lastActivityAt();
  if (!last) return Error{last.error()};
  s.last_activity_at = last.value().empty() ? s.created_at : last.value();
  auto runs = store_.pipelineRunIds();
  if (!runs) return Error{runs.error()};
  s.runs = static_cast<int>(runs->size());
  if (!runs->empty()) {
    auto rows = detail::readRunRows(store_, runs->back());
    if (!rows) return Error{rows.error()};
    s.next = detail::nextOf(rows.value());
    s.sessions_done = static_cast<int>(rows->sessions.size());
  }
  return s;
}

Result<std::optional<store::RowId>> RiderProject::currentRun() const {
  auto runs = store_.pipelineRunIds();
  if (!runs) return Error{runs.error()};
  if (runs->empty()) return std::optional<store::RowId>{};
  return std::optional<store::RowId>(runs->back());
}

Result<store::RowId> RiderProject::startRun(const Setup& setup, const RunSettings& settings) {
  if (std::string invalid = validateSetup(setup, path() + ": setup"); !invalid.empty()) {
    return Error{invalid};
  }
  if (std::string invalid = pipeline::validatePipelineOptions(settings.options); !invalid.empty()) {
    return Error{invalid};
  }
  auto name = riderName();
  if (!name) return Error{name.error()};
  auto begun = store_.beginTransaction();
  if (!begun) return Error{begun.error()};
  store::Store::Transaction transaction = std::move(begun).value();
  auto setup_id = store_.insertSetup(setup);
  if (!setup_id) return Error{setup_id.error()};
  auto rider_id = store_.insertRider(riderRecord(name.value(), settings.rig_spec));
  if (!rider_id) return Error{rider_id.error()};
  store::PipelineRunRecord run;
  run.label = settings.label;
  run.seed = static_cast<std::int64_t>(settings.options.seed);
  run.setup_id = setup_id.value();
  run.settings_json = runSettingsToJson(settings);
  run.rider_id = rider_id.value();
  auto run_id = store_.insertPipelineRun(run);
  if (!run_id) return Error{run_id.error()};
  auto completion = store_.insertStageCompletion(
      {run_id.value(), "measure", 0, 0.0, "setup '" + setup.name + "'", std::nullopt});
  if (!completion) return Error{completion.error()};
  if (auto committed = transaction.commit(); !committed) return Error{committed.error()};
  return run_id.value();
}

Result<RunSettings> RiderProject::runSettings(store::RowId run) const {
  auto stored = store_.loadPipelineRun(run);
  if (!stored) return Error{stored.error()};
  return runSettingsFromJson(stored->record.settings_json,
                             path() + ": pipeline run " + std::to_string(run));
}

Result<bool> RiderProject::updateRunSettings(store::RowId run, const RunSettings& settings) {
  if (std::string invalid = pipeline::validatePipelineOptions(settings.options); !invalid.empty()) {
    return Error{invalid};
  }
  // the check and the write in one transaction: no stage can complete in between
  auto begun = store_.beginTransaction();
  if (!begun) return Error{begun.error()};
  store::Store::Transaction transaction = std::move(begun).value();
  auto rows = detail::readRunRows(store_, run);
  if (!rows) return Error{rows.error()};
  const std::vector<SettingDifference> changed = settingDifferences(rows->settings, settings);
  if (changed.empty()) return false;
  for (const SettingDifference& d : changed) {
    const StageId fixed_by = settingFixedBy(d.field);
    if (completed(rows.value(), fixed_by)) {
      return Error{path() + ": " + d.field + " cannot change any more: " + whyFixed(fixed_by, run) +
                   " (" + d.text() + "); start a new run"};
    }
  }
  auto updated = store_.updatePipelineRunSettings(
      run, static_cast<std::int64_t>(settings.options.seed), runSettingsToJson(settings));
  if (!updated) return Error{updated.error()};
  const auto rider_id = rows->run.record.rider_id;
  if (rider_id && settings.rig_spec != rows->settings.rig_spec) {
    auto name = riderName();
    if (!name) return Error{name.error()};
    auto rider = store_.updateRider(*rider_id, riderRecord(name.value(), settings.rig_spec));
    if (!rider) return Error{rider.error()};
  }
  if (auto committed = transaction.commit(); !committed) return Error{committed.error()};
  return true;
}

Result<Setup> RiderProject::runSetup(store::RowId run) const {
  auto stored = store_.loadPipelineRun(run);
  if (!stored) return Error{stored.error()};
  if (!stored->record.setup_id) {
    return Error{path() + ": pipeline run " + std::to_string(run) + " has no setup"};
  }
  return store_.loadSetup(*stored->record.setup_id);
}

Result<store::RowId> RiderProject::addNote(const std::string& author, const std::string& text,
                                           std::optional<store::RowId> pattern_id) {
  return store_.insertNote({author, text, pattern_id, std::nullopt, std::nullopt});
}

std::vector<ProjectSummary> listProjects(const std::string& folder,
                                         std::vector<std::string>* problems) {
  std::vector<ProjectSummary> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".fescycle") continue;
    auto project = RiderProject::open(entry.path().string());
    auto summary = project ? project->summary() : Result<ProjectSummary>(Error{project.error()});
    if (summary) {
      out.push_back(std::move(summary).value());
    } else if (problems) {
      problems->push_back(summary.error());
    }
  }
  std::sort(out.begin(), out.end(), [](const ProjectSummary& a, const ProjectSummary& b) {
    return a.last_activity_at != b.last_activity_at ? a.last_activity_at > b.last_activity_at
                                                    : a.path < b.path;
  });
  return out;
}

std::string newProjectPath(const std::string& folder, const std::string& rider_name) {
  std::string stem;
  for (const char c : rider_name) {
    const bool plain = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
    stem += plain ? c : '_';
  }
  if (stem.empty()) stem = "rider";
  fs::path path = fs::path(folder) / (stem + ".fescycle");
  std::error_code ec;
  for (int n = 2; fs::exists(path, ec); ++n) {
    path = fs::path(folder) / (stem + "-" + std::to_string(n) + ".fescycle");
  }
  return path.string();
}

}  // namespace fes::project
