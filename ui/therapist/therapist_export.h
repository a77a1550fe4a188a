#pragma once
// What the workspace exports: the approved pattern as JSON (the pattern, its approval and
// stimulation), dials as SVG or PNG (the engine's SVG dial, plot/pattern_dial.h), the
// session history as CSV (approval/session_history.h) and a PDF report for the clinic
// record (QPdfWriter, A4). Each returns an empty string on success, else the reason.
#include <QString>
#include <vector>

#include "therapist/project_snapshot.h"

namespace fes::ui {

// "fescycle.approved-pattern/1": {pattern (fescycle.pattern/1), pattern_id, origin,
// parent_pattern_id, approval {therapist, approved_at, note, checksum_fnv1a64,
// checksum_ok}, stimulation (fescycle.stimulation/1, when the pattern is an edit)}.
std::string approvedPatternJson(const ProjectSnapshot& snapshot);
QString exportApprovedPattern(const ProjectSnapshot& snapshot, const QString& path);
// The patterns on dials (at most three): .svg as the engine draws it, .png rendered from it.
QString exportDials(const std::vector<approval::PatternEntry>& patterns, const QString& path,
                    int png_width_px = 1200);
QString exportHistoryCsv(const ProjectSnapshot& snapshot, const QString& path);
// Rider, approval (or "no pattern approved"), the approved and compared patterns on dials,
// the pattern list and the session history.
QString exportReportPdf(const ProjectSnapshot& snapshot,
                        const std::vector<approval::PatternEntry>& compared, const QString& path);

}  // namespace fes::ui
