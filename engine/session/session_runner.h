#pragma once
// Riding one session: every stimulator update (25 ms, pattern mode at 40 Hz) read the
// crank sensor, look up the pattern's intensities at the measured angle, send them
// through the stimulator port (the safety layer) and record what was applied. The same
// loop drives the real rig (wall clock) and the virtual cyclist (simulated clock).
#include <atomic>
#include <functional>
#include <string>

#include "pattern/pattern.h"
#include "session/recording.h"
#include "session/rig_ports.h"

namespace fes::session {

struct SessionOptions {
  double seconds = 10.0;
  double update_period_s = 0.025;
  // An assisting push at the start (paralysed riders often cannot start from rest):
  // the assist port's torque for the first assist_s seconds; those samples are marked.
  bool assisted_start = false;
  double assist_torque_Nm = 10.0;
  double assist_s = 1.0;
  // Start-up samples (marked): until the crank has turned this far forward since the
  // session began, after any assist.
  double start_up_deg = 360.0;
  // Stimulation when no crank reading has arrived yet: none.
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(double time_s, double cadence_rpm)> progress;  // every update
  std::function<void(const RecordingSample& sample)> on_sample;     // every recorded sample
};

// Rides `pattern` for options.seconds and returns the recording: samples at t = 0,
// period, ..., seconds (inclusive, so a 10-s session has 401 samples). Stops early, with
// the stimulator stopped and the reason recorded (stop_reason and stop_cause, the
// stimulator's own or refused / cancelled), when the stimulator refuses a command (safety
// stop, lost device) or on cancellation. The caller positions the crank and resets the
// clock before; rest between sessions is the caller's too.
Recording runSession(const Pattern& pattern, const std::string& name,
                     const StimulationSettings& settings, const SessionOptions& options,
                     RigPorts& rig);

}  // namespace fes::session
