#pragma once
// The stimulation a therapist sets for a pattern, and the safety bounds every edit stays
// inside. Per channel (session::channelOf(leg, group)): the current of a full-intensity
// pulse. Per stimulator: the pulse width and the frequency (a stimulation command carries
// one of each, session::StimulationCommand; the RehaStim1 too). The ramp at a window's
// edges belongs to the pattern (StimulationWindow::ramp_deg, format /2), so every ride
// applies it. clampSettings() is the one way settings are made: whatever the input (NaN,
// negative, huge), the result lies inside the bounds. A run whose sessions vary an
// approved edit rides with the edit's settings (project/approved_base.h).
#include <array>
#include <string>

#include "core/result.h"
#include "pattern/pattern.h"
#include "session/rig_ports.h"

namespace fes::approval {

// The safety limits as the engine sees them (devices::SafetyLimits converts to this;
// the engine does not depend on devices/).
struct StimulationBounds {
  std::array<double, session::kStimulationChannels> max_current_mA{126, 126, 126, 126, 126, 126};
  double max_pulse_width_us = 500.0;
  double min_frequency_Hz = 10.0, max_frequency_Hz = 50.0;
};

struct StimulationSettingsEdit {
  std::array<double, session::kStimulationChannels> current_mA{100, 100, 100, 100, 100, 100};
  double pulse_width_us = 300.0;
  double frequency_Hz = 40.0;
  bool operator==(const StimulationSettingsEdit&) const = default;
};

// Every field into its bound: currents in [0, max of the channel], pulse width in
// [0, max], frequency in [min, max]; NaN becomes the lower end.
StimulationSettingsEdit clampSettings(const StimulationSettingsEdit& settings,
                                      const StimulationBounds& bounds);
// Empty when every field is inside the bounds; else the first field outside, named.
std::string checkSettings(const StimulationSettingsEdit& settings, const StimulationBounds& bounds);

// From / to what a run rides with (session::StimulationSettings: currents, width, frequency).
StimulationSettingsEdit settingsFrom(const session::StimulationSettings& run);
session::StimulationSettings toRunSettings(const StimulationSettingsEdit& settings);

// "100/100/100/100/100/100 mA, 300 us, 40 Hz" (one value when all channels agree: "100 mA")
std::string describeSettings(const StimulationSettingsEdit& settings);

// "fescycle.stimulation/1" JSON (pattern_edits.stimulation_json and the exported pattern).
// A "ramp_deg" of rows written before ramps moved into the pattern is read and ignored.
std::string toJson(const StimulationSettingsEdit& settings);
Result<StimulationSettingsEdit> parseStimulationSettings(const std::string& json,
                                                         const std::string& where);

}  // namespace fes::approval
