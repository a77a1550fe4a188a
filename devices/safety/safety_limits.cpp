#include "safety/safety_limits.h"

#include <charconv>
#include <cmath>

namespace fes::devices {
namespace {

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

// "" when lo <= v <= hi (finite), else the message
std::string check(const std::string& source, const std::string& field, double v, double lo,
                  double hi, const char* unit) {
  if (std::isfinite(v) && v >= lo && v <= hi) return {};
  return source + ": " + field + " = " + number(v) + " is outside the allowed range [" +
         number(lo) + ", " + number(hi) + "] " + unit;
}

}  // namespace

std::string validateSafetyLimits(const SafetyLimits& l, const std::string& source) {
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    const int leg = c / kMuscleGroupCount;
    const std::string field = std::string("max_current_mA[") + (leg == 0 ? "right " : "left ") +
                              toString(static_cast<MuscleGroup>(c % kMuscleGroupCount)) + "]";
    if (auto m = check(source, field, l.max_current_mA[c], 0.0, kDeviceMaxCurrent_mA, "mA");
        !m.empty()) {
      return m;
    }
  }
  for (const auto& m : {
           check(source, "max_pulse_width_us", l.max_pulse_width_us, 0.0, kDeviceMaxPulseWidth_us,
                 "us"),
           check(source, "min_frequency_Hz", l.min_frequency_Hz, 1.0, kDeviceMaxFrequency_Hz, "Hz"),
           check(source, "max_frequency_Hz", l.max_frequency_Hz, l.min_frequency_Hz,
                 kDeviceMaxFrequency_Hz, "Hz (at least min_frequency_Hz)"),
           check(source, "max_current_rise_mA_per_s", l.max_current_rise_mA_per_s, 1.0, 1.0e5,
                 "mA/s"),
           check(source, "stale_sensor_timeout_s", l.stale_sensor_timeout_s, 0.005, 1.0, "s"),
           check(source, "stall_cadence_rpm", l.stall_cadence_rpm, 0.0, 30.0, "RPM"),
           check(source, "stall_time_s", l.stall_time_s, 0.5, 60.0, "s"),
       }) {
    if (!m.empty()) return m;
  }
  return {};
}

}  // namespace fes::devices
