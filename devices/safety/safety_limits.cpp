#include "safety/safety_limits.h"

#include <algorithm>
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

std::string channelField(const char* name, int c) {
  const int leg = c / kMuscleGroupCount;
  return std::string(name) + "[" + (leg == 0 ? "right " : "left ") +
         toString(static_cast<MuscleGroup>(c % kMuscleGroupCount)) + "]";
}

// a relative tolerance for comparing a configured value with a limit computed from it
constexpr double kRelEps = 1e-9;

}  // namespace

std::string validateSafetyLimits(const SafetyLimits& l, const std::string& source) {
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    const std::string field = channelField("max_current_mA", c);
    if (auto m = check(source, field, l.max_current_mA[c], 0.0, kDeviceMaxCurrent_mA, "mA");
        !m.empty()) {
      return m;
    }
  }
  for (const auto& m : {
           check(source, "max_pulse_width_us", l.max_pulse_width_us, 0.0, kDeviceMaxPulseWidth_us,
                 "us"),
           check(source, "max_charge_per_pulse_uC", l.max_charge_per_pulse_uC, 0.0,
                 kDeviceMaxChargePerPulse_uC, "uC"),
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

Result<SafetyLimits> limitsFromSettings(const session::StimulationSettings& settings,
                                        const std::string& source) {
  SafetyLimits limits;
  double max_current = 0.0;
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    const double current = settings.max_current_mA[static_cast<std::size_t>(c)];
    if (auto m = check(source, channelField("max_current_mA", c), current, 0.0,
                       kDeviceMaxCurrent_mA, "mA (the stimulator's range)");
        !m.empty()) {
      return Error{m};
    }
    limits.max_current_mA[static_cast<std::size_t>(c)] = current;
    max_current = std::max(max_current, current);
  }
  if (auto m = check(source, "pulse_width_us", settings.pulse_width_us, 0.0,
                     kDeviceMaxPulseWidth_us, "us (the stimulator's range)");
      !m.empty()) {
    return Error{m};
  }
  if (auto m = check(source, "frequency_Hz", settings.frequency_Hz, 1.0, kDeviceMaxFrequency_Hz,
                     "Hz (the stimulator's range)");
      !m.empty()) {
    return Error{m};
  }
  limits.max_pulse_width_us = settings.pulse_width_us;
  // the window keeps its default lower end unless the configured frequency is below it
  limits.min_frequency_Hz = std::min(limits.min_frequency_Hz, settings.frequency_Hz);
  limits.max_frequency_Hz = settings.frequency_Hz;
  limits.max_charge_per_pulse_uC =
      std::min(kDeviceMaxChargePerPulse_uC, max_current * settings.pulse_width_us / 1000.0);
  if (auto m = validateSafetyLimits(limits, source); !m.empty()) return Error{m};
  return limits;
}

std::string checkSettingsWithinLimits(const session::StimulationSettings& settings,
                                      const SafetyLimits& limits, const std::string& source) {
  const auto above = [&](const std::string& field, double v, double limit, const char* unit) {
    if (std::isfinite(v) && v <= limit * (1.0 + kRelEps)) return std::string{};
    return source + ": " + field + " = " + number(v) + " " + unit + " exceeds the safety limit " +
           number(limit) + " " + unit;
  };
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    const auto k = static_cast<std::size_t>(c);
    if (auto m = above(channelField("max_current_mA", c), settings.max_current_mA[k],
                       limits.max_current_mA[k], "mA");
        !m.empty()) {
      return m;
    }
    if (auto m = above(channelField("charge_per_pulse_uC", c),
                       settings.max_current_mA[k] * settings.pulse_width_us / 1000.0,
                       limits.max_charge_per_pulse_uC, "uC");
        !m.empty()) {
      return m;
    }
  }
  if (auto m = above("pulse_width_us", settings.pulse_width_us, limits.max_pulse_width_us, "us");
      !m.empty()) {
    return m;
  }
  const double f = settings.frequency_Hz;
  if (!(std::isfinite(f) && f >= limits.min_frequency_Hz * (1.0 - kRelEps) &&
        f <= limits.max_frequency_Hz * (1.0 + kRelEps))) {
    return source + ": frequency_Hz = " + number(f) + " Hz is outside the safety limits [" +
           number(limits.min_frequency_Hz) + ", " + number(limits.max_frequency_Hz) + "] Hz";
  }
  return {};
}

}  // namespace fes::devices
