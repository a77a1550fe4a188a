#include "approval/approval.h"

#include <algorithm>
#include <map>

#include "approval/checksum.h"

namespace fes::approval {

Result<store::RowId> approvePattern(store::Store& db, store::RowId pattern_id,
                                    const std::string& therapist, const std::string& note) {
  if (therapist.find_first_not_of(" \t") == std::string::npos) {
    return Error{db.path() + ": an approval needs the therapist's name"};
  }
  auto json = db.patternJson(pattern_id);
  if (!json) return Error{json.error()};
  auto begun = db.beginTransaction();
  if (!begun) return Error{begun.error()};
  store::Store::Transaction transaction = std::move(begun).value();
  auto active = db.activeApproval();
  if (!active) return Error{active.error()};
  if (active.value()) {
    auto revoked =
        db.revokeApproval(active.value()->id, therapist,
                          "replaced by the approval of pattern " + std::to_string(pattern_id));
    if (!revoked) return Error{revoked.error()};
  }
  store::ApprovalRecord record;
  record.pattern_id = pattern_id;
  record.therapist = therapist;
  record.note = note;
  record.checksum = checksumHex(json.value());
  auto id = db.insertApproval(record);
  if (!id) return Error{id.error()};
  if (auto committed = transaction.commit(); !committed) return Error{committed.error()};
  return id.value();
}

Result<store::RowId> revokeActiveApproval(store::Store& db, const std::string& therapist,
                                          const std::string& note) {
  if (therapist.find_first_not_of(" \t") == std::string::npos) {
    return Error{db.path() + ": a revocation needs the therapist's name"};
  }
  auto active = db.activeApproval();
  if (!active) return Error{active.error()};
  if (!active.value()) return Error{db.path() + ": no pattern is approved"};
  auto revoked = db.revokeApproval(active.value()->id, therapist, note);
  if (!revoked) return Error{revoked.error()};
  return active.value()->id;
}

Result<std::optional<ApprovedPattern>> approvedPattern(const store::Store& db) {
  auto active = db.activeApproval();
  if (!active) return Error{active.error()};
  if (!active.value()) return std::optional<ApprovedPattern>{};
  ApprovedPattern out;
  out.approval = *active.value();
  auto pattern = db.loadPattern(out.approval.record.pattern_id);
  if (!pattern) return Error{pattern.error()};
  out.pattern = std::move(pattern).value();
  auto json = db.patternJson(out.approval.record.pattern_id);
  if (!json) return Error{json.error()};
  out.checksum_ok = checksumHex(json.value()) == out.approval.record.checksum;
  return std::optional<ApprovedPattern>(std::move(out));
}

Result<store::RowId> saveTherapistEdit(store::Store& db, const TherapistEdit& edit,
                                       const StimulationBounds& bounds) {
  if (const std::string problem = validatePattern(edit.pattern, "the edited pattern");
      !problem.empty()) {
    return Error{problem};
  }
  auto parent = db.loadPattern(edit.parent_id);
  if (!parent) return Error{parent.error()};
  const StimulationSettingsEdit stimulation = clampSettings(edit.stimulation, bounds);
  auto begun = db.beginTransaction();
  if (!begun) return Error{begun.error()};
  store::Store::Transaction transaction = std::move(begun).value();
  auto id = db.insertPattern({edit.pattern, store::PatternOrigin::manual, edit.parent_id});
  if (!id) return Error{id.error()};
  auto saved = db.insertPatternEdit({id.value(), edit.therapist, toJson(stimulation)});
  if (!saved) return Error{saved.error()};
  if (auto committed = transaction.commit(); !committed) return Error{committed.error()};
  return id.value();
}

std::string originLabel(const std::string& origin) {
  static const std::map<std::string, std::string> labels = {{"default", "default"},
                                                            {"model_based", "model-based"},
                                                            {"session_variant", "session variant"},
                                                            {"fine_tuned", "fine-tuned"},
                                                            {"emg", "EMG-based"},
                                                            {"manual", "manual"},
                                                            {"therapist", "therapist"}};
  const auto it = labels.find(origin);
  return it == labels.end() ? origin : it->second;
}

Result<std::vector<PatternEntry>> patternCatalogue(const store::Store& db) {
  auto ids = db.patternIds();
  if (!ids) return Error{ids.error()};
  auto approvals = db.approvals();
  if (!approvals) return Error{approvals.error()};
  auto evaluations = db.evaluations();
  if (!evaluations) return Error{evaluations.error()};
  // which run made a pattern: its training, its sessions, its evaluations
  std::map<store::RowId, store::RowId> run_of;
  for (const auto& e : evaluations.value()) {
    if (e.record.pipeline_run_id) run_of.emplace(e.record.pattern_id, *e.record.pipeline_run_id);
  }
  auto runs = db.pipelineRunIds();
  if (!runs) return Error{runs.error()};
  for (const store::RowId run : runs.value()) {
    for (const auto kind : {store::TrainingKind::sac, store::TrainingKind::cql}) {
      auto trainings = db.trainingRunIds(run, kind);
      if (!trainings) return Error{trainings.error()};
      for (const store::RowId t : trainings.value()) {
        auto training = db.loadTrainingRun(t);
        if (!training) return Error{training.error()};
        if (training->produced_pattern_id) run_of[*training->produced_pattern_id] = run;
      }
    }
  }
  std::vector<PatternEntry> out;
  for (const store::RowId id : ids.value()) {
    auto stored = db.loadPattern(id);
    if (!stored) return Error{stored.error()};
    PatternEntry entry;
    entry.stored = std::move(stored).value();
    entry.origin = toString(entry.stored.record.origin);
    auto edit = db.patternEdit(id);
    if (!edit) return Error{edit.error()};
    if (edit.value()) {
      entry.origin = "therapist";
      entry.therapist = edit.value()->therapist;
      auto settings =
          parseStimulationSettings(edit.value()->stimulation_json, db.path() + ": pattern_edits");
      if (settings) entry.stimulation = settings.value();
    }
    if (const auto it = run_of.find(id); it != run_of.end()) {
      entry.run_id = it->second;
    } else if (entry.stored.record.parent_pattern_id) {
      // a variant or an edit belongs with the run of its parent
      for (const PatternEntry& earlier : out) {
        if (earlier.stored.id == *entry.stored.record.parent_pattern_id)
          entry.run_id = earlier.run_id;
      }
    }
    for (const auto& a : approvals.value()) {
      if (a.record.pattern_id != id) continue;
      entry.approvals.push_back(a);
      if (a.active()) entry.approved = true;
    }
    for (const auto& e : evaluations.value()) {
      if (e.record.pattern_id != id) continue;
      (e.record.rider_id ? entry.rider_evaluation : entry.model_evaluation) = e;
    }
    out.push_back(std::move(entry));
  }
  return out;
}

}  // namespace fes::approval
