#include "safety/stimulation_bounds.h"

namespace fes::devices {

approval::StimulationBounds stimulationBounds(const SafetyLimits& limits) {
  approval::StimulationBounds b;
  b.max_current_mA = limits.max_current_mA;
  b.max_pulse_width_us = limits.max_pulse_width_us;
  b.min_frequency_Hz = limits.min_frequency_Hz;
  b.max_frequency_Hz = limits.max_frequency_Hz;
  return b;
}

}  // namespace fes::devices
