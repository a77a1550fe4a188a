#pragma once
// A rider's sessions over time, as the therapist's History tab and its CSV show them.
// Definitions (units in the names):
// - mean_rpm: the session's stored mean cadence (sessions.mean_rpm, the samples the
//   session counted).
// - revolutions: ∫ cadence dt over every sample (cadence_rpm / 60 × sample period), net
//   forward crank revolutions.
// - pedal_distance_m: revolutions × 2π × crank arm (the run's setup): the path a pedal
//   travelled. A trainer has no road distance; this is the one the rig defines.
// - charge_mC, the stimulation dose: Σ over channels and samples of
//   current × pulse width × frequency × sample period, where current = the applied
//   normalised stimulation × the channel's configured current (the run's settings) —
//   the electric charge delivered (1 mA × 1 µs × 1 Hz × 1 s = 1e-6 mC).
// - per-leg contribution: only where the rig measures per-leg torque; the virtual rig and
//   the RehaStim1 rig do not, so it is left empty (leg_share_right nullopt).
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "session/recording.h"
#include "session/rig_ports.h"
#include "store/store.h"

namespace fes::approval {

struct SessionHistoryRow {
  store::RowId session_id = 0;
  std::optional<store::RowId> run_id;
  int ordinal = 0;
  std::string kind;  // adjustment / evaluation
  std::string label, created_at;
  store::RowId pattern_id = 0;
  double duration_s = 0.0;  // samples × sample period
  std::optional<double> mean_rpm;
  double revolutions = 0.0;
  double pedal_distance_m = 0.0;
  double charge_mC = 0.0;
  std::optional<double> leg_share_right;  // right leg's share of the crank work, if measured
  bool stopped_by_safety = false;
  std::vector<std::string> notes;  // "author: text" of the notes about the session
};

// Net forward revolutions of a recording (∫ cadence dt).
double revolutionsOf(const session::Recording& recording);
// The charge the recording's stimulation delivered with these settings, mC.
double chargeMilliCoulomb(const session::Recording& recording,
                          const session::StimulationSettings& settings);

// Every session of the project (or one run's), oldest first.
[[nodiscard]] Result<std::vector<SessionHistoryRow>> sessionHistory(
    const store::Store& db, std::optional<store::RowId> run = std::nullopt);

// "fescycle.session-history/1" CSV: a header line, one line per session, '.' decimals,
// text fields quoted.
std::string historyCsv(const std::vector<SessionHistoryRow>& rows);

}  // namespace fes::approval
