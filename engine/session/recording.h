#pragma once
// What a session records: timestamped crank angle and cadence as measured, and the
// stimulation actually applied (after the safety layer), one sample per stimulator
// update. Assisted and start-up samples are marked so they can be discarded.
#include <array>
#include <string>
#include <vector>

#include "pattern/pattern.h"

namespace fes::session {

struct RecordingSample {
  double time_s = 0.0;           // from the session's start
  double crank_angle_deg = 0.0;  // measured right crank angle, [0, 360)
  double cadence_rpm = 0.0;      // measured
  // normalised intensity actually applied per muscle group (current / the channel's
  // configured maximum), right and left leg
  std::array<double, kMuscleGroupCount> stimulation_right{}, stimulation_left{};
  bool assisted = false;  // an assisting push acted on the crank
  bool start_up = false;  // before the rider's own pedalling was established
};

struct Recording {
  std::string session;             // e.g. "session 3: rotate +10 deg"
  Pattern pattern;                 // what the session was asked to ride
  double sample_period_s = 0.025;  // the stimulator update period
  std::vector<RecordingSample> samples;
  bool stopped_by_safety = false;  // the safety layer ended the session early
  std::string stop_reason;         // why, when it did
};

}  // namespace fes::session
