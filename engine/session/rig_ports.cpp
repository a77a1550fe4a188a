#include "session/rig_ports.h"

#include <algorithm>

namespace fes::session {

StimulationCommand commandFor(const StimulationSettings& settings,
                              const std::array<double, kMuscleGroupCount>& right,
                              const std::array<double, kMuscleGroupCount>& left) {
  StimulationCommand command;
  command.frequency_Hz = settings.frequency_Hz;
  for (int leg = 0; leg < 2; ++leg) {
    const auto& intensity = leg == 0 ? right : left;
    for (int g = 0; g < kMuscleGroupCount; ++g) {
      const int c = leg * kMuscleGroupCount + g;
      const double i = std::clamp(intensity[g], 0.0, 1.0);
      command.channels[c].current_mA = i * settings.max_current_mA[c];
      command.channels[c].pulse_width_us = i > 0.0 ? settings.pulse_width_us : 0.0;
    }
  }
  return command;
}

double intensityOf(const StimulationSettings& settings, const StimulationCommand& command,
                   int channel) {
  const double max = settings.max_current_mA[channel];
  if (!(max > 0.0) || command.channels[channel].pulse_width_us <= 0.0) return 0.0;
  return std::clamp(command.channels[channel].current_mA / max, 0.0, 1.0);
}

}  // namespace fes::session
