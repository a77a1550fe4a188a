#pragma once
// A recording as CSV, one row per sample (what the report folder keeps per session):
//   time_s,crank_angle_deg,cadence_rpm,quadriceps_right,hamstrings_right,
//   gluteus_maximus_right,quadriceps_left,hamstrings_left,gluteus_maximus_left,
//   assisted,start_up
// Stimulation columns are the normalised intensity actually applied, [0, 1].
#include <string>

#include "session/recording.h"

namespace fes::session {

std::string toCsv(const Recording& recording);

}  // namespace fes::session
