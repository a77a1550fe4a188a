#pragma once
// The safety limits as the engine's therapist edits see them (approval::StimulationBounds:
// the engine does not depend on devices/): every edit is clamped into these.
#include "approval/stimulation_settings.h"
#include "safety/safety_limits.h"

namespace fes::devices {

approval::StimulationBounds stimulationBounds(const SafetyLimits& limits);

}  // namespace fes::devices
