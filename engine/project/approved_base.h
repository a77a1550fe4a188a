#pragma once
// Schema 3: a new run's sessions vary the pattern the therapist approved, when one is
// (engine/approval/approval.h). measureStage asks approvedBase() and records the choice in
// the run's settings (RunSettings::base_pattern_id), so a resumed run keeps the base it
// began with, whatever is approved later. A project with no approval runs as before.
#include <optional>
#include <string>

#include "core/result.h"
#include "project/rider_project.h"
#include "session/rig_ports.h"

namespace fes::project {

struct ApprovedBase {
  std::optional<store::RowId> pattern_id, approval_id;  // empty: the model-based pattern
  // a therapist's edit's stimulation (currents, pulse width, frequency): the run's
  // sessions use it instead of the run's own; empty for other patterns
  std::optional<session::StimulationSettings> stimulation;
  // one line for the user: "sessions vary the approved pattern 12 'X' (approved by A on
  // 2026-...; checksum 0123...)" or why the approved pattern is not used; empty when the
  // project has no approval
  std::string message;
};

// What a new run with these settings would vary. The approved pattern is not used (and
// `message` says why) when its row no longer matches the approval's checksum, it
// stimulates a muscle group the run does not (settings.options.muscles), or its edit's
// stored stimulation no longer reads.
[[nodiscard]] Result<ApprovedBase> approvedBase(const RiderProject& project,
                                                const RunSettings& settings);

// The pattern a run's sessions vary: its approved base when it began with one, else its
// model-based pattern (an error before training has stored that).
[[nodiscard]] Result<Pattern> sessionBasePattern(const RiderProject& project, store::RowId run);

// The line a run with an approved base reports (empty for a run without one).
[[nodiscard]] Result<std::string> runBaseText(const RiderProject& project, store::RowId run);

}  // namespace fes::project
