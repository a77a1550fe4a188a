#include "project/approved_base.h"

#include "approval/approval.h"
#include "approval/stimulation_settings.h"
#include "project/run_rows.h"

namespace fes::project {

namespace {

std::string describe(const approval::ApprovedPattern& a) {
  return "pattern " + std::to_string(a.pattern.id) + " '" + a.pattern.record.pattern.name +
         "' (approved by " + a.approval.record.therapist + " on " + a.approval.record.approved_at +
         ", approval " + std::to_string(a.approval.id) + ", FNV-1a-64 " +
         a.approval.record.checksum + ")";
}

}  // namespace

Result<ApprovedBase> approvedBase(const RiderProject& project, const RunSettings& settings) {
  auto approved = approval::approvedPattern(project.store());
  if (!approved) return Error{approved.error()};
  ApprovedBase base;
  if (!approved.value()) return base;
  const approval::ApprovedPattern& a = *approved.value();
  if (!a.checksum_ok) {
    base.message = "the approved " + describe(a) +
                   " is NOT used: its stored content no longer matches the approval's checksum; "
                   "the sessions vary the model-based pattern";
    return base;
  }
  const Pattern& pattern = a.pattern.record.pattern;
  for (const Leg leg : {Leg::right, Leg::left}) {
    for (const StimulationWindow& w : pattern.windows(leg)) {
      if (static_cast<int>(w.muscle) >= settings.options.muscles) {
        base.message = "the approved " + describe(a) + " is NOT used: it stimulates " +
                       toString(w.muscle) + ", this run " +
                       std::to_string(settings.options.muscles) +
                       " muscle groups; the sessions vary the model-based pattern";
        return base;
      }
    }
  }
  // a therapist's edit carries its own stimulation; the sessions use it
  auto edit = project.store().patternEdit(a.pattern.id);
  if (!edit) return Error{edit.error()};
  std::string stimulation_text;
  if (edit.value()) {
    auto parsed = approval::parseStimulationSettings(
        edit.value()->stimulation_json,
        project.path() + ": pattern_edits of pattern " + std::to_string(a.pattern.id));
    if (!parsed) {
      base.message = "the approved " + describe(a) + " is NOT used: " + parsed.error() +
                     "; the sessions vary the model-based pattern";
      return base;
    }
    base.stimulation = approval::toRunSettings(parsed.value());
    stimulation_text =
        ", with the therapist's stimulation (" + approval::describeSettings(parsed.value()) + ")";
  }
  base.pattern_id = a.pattern.id;
  base.approval_id = a.approval.id;
  base.message = "the sessions vary the approved " + describe(a) + stimulation_text;
  return base;
}

Result<Pattern> sessionBasePattern(const RiderProject& project, store::RowId run) {
  auto rows = detail::readRunRows(project.store(), run);
  if (!rows) return Error{rows.error()};
  auto base = detail::sessionBaseOf(project.store(), rows.value());
  if (!base) return Error{base.error()};
  return base->record.pattern;
}

Result<std::string> runBaseText(const RiderProject& project, store::RowId run) {
  auto settings = project.runSettings(run);
  if (!settings) return Error{settings.error()};
  if (!settings->base_pattern_id) return std::string();
  auto pattern = project.store().loadPattern(*settings->base_pattern_id);
  if (!pattern) return Error{pattern.error()};
  std::string text = "the sessions of run " + std::to_string(run) + " vary the approved pattern " +
                     std::to_string(pattern->id) + " '" + pattern->record.pattern.name + "'";
  if (settings->base_approval_id) {
    auto approvals = project.store().approvals();
    if (!approvals) return Error{approvals.error()};
    for (const auto& a : approvals.value()) {
      if (a.id != *settings->base_approval_id) continue;
      text += " (approved by " + a.record.therapist + " on " + a.record.approved_at +
              ", FNV-1a-64 " + a.record.checksum + ")";
    }
  }
  auto edit = project.store().patternEdit(pattern->id);
  if (!edit) return Error{edit.error()};
  if (edit.value()) {
    text += ", with the therapist's stimulation (" +
            approval::describeSettings(approval::settingsFrom(settings->options.stimulation)) + ")";
  }
  return text;
}

}  // namespace fes::project
