#pragma once
// What a session records: timestamped crank angle and cadence as measured, and the
// stimulation actually applied (after the safety layer), one sample per stimulator
// update. Assisted and start-up samples are marked so they can be discarded.
#include <array>
#include <string>
#include <vector>

#include "pattern/pattern.h"
#include "session/stop_cause.h"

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
  std::string stop_reason;         // why, when it did, for people (reports, the store)
  // the same as a type, for the pipeline's decision at the end of the ride (pipeline.h):
  // none for a complete session, cancelled for a cancel without a safety stop. Not stored
  // (engine/store): a reloaded recording is never classified again, the store keeps the
  // decision itself (SessionRecord::stopped_early and which rows are the run's sessions),
  // so a recording read back has none here and its stop_reason text.
  StopCause stop_cause = StopCause::none;
};

}  // namespace fes::session
