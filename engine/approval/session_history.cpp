#include "approval/session_history.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

#include "project/run_settings_json.h"

namespace fes::approval {

namespace {

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

std::string num(double v, const char* format = "%.3f") {
  char text[48];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

}  // namespace

double revolutionsOf(const session::Recording& recording) {
  double revolutions = 0.0;
  for (const auto& s : recording.samples) {
    revolutions += s.cadence_rpm / 60.0 * recording.sample_period_s;
  }
  return revolutions;
}

double chargeMilliCoulomb(const session::Recording& recording,
                          const session::StimulationSettings& settings) {
  double sum = 0.0;  // mA × µs × Hz × s
  for (const auto& s : recording.samples) {
    for (int m = 0; m < kMuscleGroupCount; ++m) {
      const auto group = static_cast<MuscleGroup>(m);
      sum += s.stimulation_right[m] * settings.max_current_mA[session::channelOf(0, group)];
      sum += s.stimulation_left[m] * settings.max_current_mA[session::channelOf(1, group)];
    }
  }
  return sum * settings.pulse_width_us * settings.frequency_Hz * recording.sample_period_s * 1e-6;
}

Result<std::vector<SessionHistoryRow>> sessionHistory(const store::Store& db,
                                                      std::optional<store::RowId> run) {
  auto ids = db.sessionIds(run);
  if (!ids) return Error{ids.error()};
  auto notes = db.notes();
  if (!notes) return Error{notes.error()};
  struct RunInfo {
    session::StimulationSettings stimulation;
    double crank_arm_m = 0.0;
  };
  std::map<store::RowId, RunInfo> runs;
  auto runInfo = [&](std::optional<store::RowId> id) -> Result<RunInfo> {
    if (!id) return RunInfo{};
    if (const auto it = runs.find(*id); it != runs.end()) return it->second;
    auto stored = db.loadPipelineRun(*id);
    if (!stored) return Error{stored.error()};
    RunInfo info;
    auto settings = project::runSettingsFromJson(
        stored->record.settings_json, db.path() + ": pipeline run " + std::to_string(*id));
    if (settings) info.stimulation = settings->options.stimulation;
    if (stored->record.setup_id) {
      auto setup = db.loadSetup(*stored->record.setup_id);
      if (setup) info.crank_arm_m = setup->crank_arm_m;
    }
    runs.emplace(*id, info);
    return info;
  };
  std::vector<SessionHistoryRow> rows;
  for (const store::RowId id : ids.value()) {
    auto session = db.loadSession(id);
    if (!session) return Error{session.error()};
    auto info = runInfo(session->record.pipeline_run_id);
    if (!info) return Error{info.error()};
    SessionHistoryRow row;
    row.session_id = id;
    row.run_id = session->record.pipeline_run_id;
    row.ordinal = session->record.ordinal;
    row.kind = toString(session->record.kind);
    row.label = session->recording.session;
    row.created_at = session->created_at;
    row.pattern_id = session->record.pattern_id;
    row.duration_s =
        static_cast<double>(session->recording.samples.size()) * session->recording.sample_period_s;
    row.mean_rpm = session->record.mean_rpm;
    row.revolutions = revolutionsOf(session->recording);
    row.pedal_distance_m = row.revolutions * 2.0 * std::numbers::pi * info->crank_arm_m;
    row.charge_mC = chargeMilliCoulomb(session->recording, info->stimulation);
    row.stopped_by_safety = session->recording.stopped_by_safety;
    for (const auto& n : notes.value()) {
      if (n.record.session_id == id) row.notes.push_back(n.record.author + ": " + n.record.text);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string historyCsv(const std::vector<SessionHistoryRow>& rows) {
  std::string csv =
      "session_id,run_id,kind,ordinal,created_at,label,pattern_id,duration_s,mean_rpm,"
      "revolutions,pedal_distance_m,charge_mC,leg_share_right,stopped_by_safety,notes\n";
  for (const auto& r : rows) {
    std::string notes;
    for (const auto& n : r.notes) notes += (notes.empty() ? "" : " | ") + n;
    csv += std::to_string(r.session_id) + "," + (r.run_id ? std::to_string(*r.run_id) : "") + "," +
           r.kind + "," + std::to_string(r.ordinal) + "," + r.created_at + "," + quoted(r.label) +
           "," + std::to_string(r.pattern_id) + "," + num(r.duration_s) + "," +
           (r.mean_rpm ? num(*r.mean_rpm) : "") + "," + num(r.revolutions) + "," +
           num(r.pedal_distance_m) + "," + num(r.charge_mC, "%.6f") + "," +
           (r.leg_share_right ? num(*r.leg_share_right) : "") + "," +
           (r.stopped_by_safety ? "1" : "0") + "," + quoted(notes) + "\n";
  }
  return csv;
}

}  // namespace fes::approval
