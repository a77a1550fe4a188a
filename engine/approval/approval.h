#pragma once
// Signing a pattern off, and the catalogue of a rider's patterns as the therapist sees
// them, over the project store (engine/store/SCHEMA.md, schema 3). An approval records
// who, when, which pattern, a note and the FNV-1a-64 checksum of the pattern's stored
// JSON (checksum.h); approving another pattern revokes the active approval in the same
// transaction; a revocation keeps the row. A therapist's edit is a new patterns row
// (origin manual, parent = the edited pattern) with a pattern_edits row: nothing is
// overwritten.
#include <optional>
#include <string>
#include <vector>

#include "approval/stimulation_settings.h"
#include "core/result.h"
#include "store/store.h"

namespace fes::approval {

// Approves `pattern_id` (refused: an empty therapist name, a missing pattern). Any active
// approval is revoked first, by the same therapist, with "replaced by approval of pattern N".
[[nodiscard]] Result<store::RowId> approvePattern(store::Store& db, store::RowId pattern_id,
                                                  const std::string& therapist,
                                                  const std::string& note);
// Revokes the active approval; refused when there is none.
[[nodiscard]] Result<store::RowId> revokeActiveApproval(store::Store& db,
                                                        const std::string& therapist,
                                                        const std::string& note);

struct ApprovedPattern {
  store::StoredApproval approval;
  store::StoredPattern pattern;
  bool checksum_ok = false;  // the pattern row still has the approved content
};
// The active approval and its pattern; nothing when no pattern is approved.
[[nodiscard]] Result<std::optional<ApprovedPattern>> approvedPattern(const store::Store& db);

// A therapist's edit of `parent_id`, stored as a new pattern. The settings are clamped to
// the bounds before they are stored; the pattern must pass validatePattern.
struct TherapistEdit {
  Pattern pattern;
  store::RowId parent_id = 0;
  std::string therapist;
  StimulationSettingsEdit stimulation;
};
[[nodiscard]] Result<store::RowId> saveTherapistEdit(store::Store& db, const TherapistEdit& edit,
                                                     const StimulationBounds& bounds);

// One pattern as the workspace lists it.
struct PatternEntry {
  store::StoredPattern stored;
  std::string origin;     // patterns.origin, or "therapist" for a therapist's edit
  std::string therapist;  // of an edit
  std::optional<StimulationSettingsEdit> stimulation;  // of an edit
  std::optional<store::RowId> run_id;  // the run that made it (training, session, evaluation)
  bool approved = false;               // the active approval's pattern
  std::vector<store::StoredApproval> approvals;  // every approval of it, active or revoked
  // the newest evaluation on the rider (rider_id set) and on the model (rider_id NULL)
  std::optional<store::StoredEvaluation> rider_evaluation, model_evaluation;
};
[[nodiscard]] Result<std::vector<PatternEntry>> patternCatalogue(const store::Store& db);

// "model-based", "session variant", "fine-tuned", "EMG-based", "therapist", ...
std::string originLabel(const std::string& origin);

}  // namespace fes::approval
