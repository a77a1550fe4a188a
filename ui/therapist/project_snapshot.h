#pragma once
// What the workspace shows of one rider project, read in one go through a connection of
// its own (WAL: reading never blocks a process that is writing the project, and never
// holds a write transaction). readSnapshot() is what every refresh calls.
#include <QString>
#include <optional>
#include <string>
#include <vector>

#include "approval/approval.h"
#include "approval/pattern_edits.h"
#include "approval/session_history.h"
#include "project/rider_project.h"

namespace fes::ui {

struct ProjectSnapshot {
  std::string path;
  project::ProjectSummary summary;
  std::optional<store::RowId> current_run;
  std::vector<approval::PatternEntry> patterns;
  std::vector<approval::SessionHistoryRow> history;
  std::optional<approval::ApprovedPattern> approved;
  std::vector<store::StoredApproval> approvals;
  std::string last_session_at;  // created_at of the newest session, empty when none
};

[[nodiscard]] Result<ProjectSnapshot> readSnapshot(const project::RiderProject& project);

// "model-based", "therapist (Dr. X)", ... for tables and dials.
QString patternOriginText(const approval::PatternEntry& entry);
// "#12 model-based 2026-12-17 16:05" — a pattern's label on a dial and in lists.
QString patternLabel(const approval::PatternEntry& entry);
// The muscle a difference line is about: "quadriceps", or "left quadriceps" when either
// pattern has unlinked legs.
QString differenceMuscleText(const approval::WindowDifference& difference);
// "2026-12-17 16:05" from an ISO-8601 UTC stamp (UTC, to the minute).
QString shortTime(const std::string& iso);

}  // namespace fes::ui
