#pragma once
// How `fescycle --headless` ends when a session is cut short, after stimulation is off:
// by SIGINT / SIGTERM (the channels stopped first, on the signal's watcher thread), or by a
// safety stop its rig cannot clear (the device bus's bike or stimulator lost, an emergency
// stop). Either way the session's samples so far are in the project as a stopped-early
// session with its cause (schema 4, not one of the run's ten), the completed stages stay,
// and the same command continues from the session that was cut short. Each prints one
// line on stderr with the cause and the measured stop, and returns the exit code.
#include <string>

#include "headless_rig.h"
#include "interrupt_stop.h"
#include "project/rider_project.h"
#include "project/stages.h"

namespace fes::app {

// A signal ended the run: exit 128 + N (SIGINT 130, SIGTERM 143).
int reportInterruption(const InterruptStop& interrupt, const devices::SafetyLayer& layer,
                       const project::RiderProject& project, store::RowId run,
                       const project::NextStage& next);

// Stage `next` failed with `error` while the layer is latched: exit kExitSafetyStop.
int reportSafetyStop(const HeadlessRig& rig, const project::RiderProject& project, store::RowId run,
                     const project::NextStage& next, const std::string& error);

}  // namespace fes::app
