#include "approval/stimulation_settings.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace fes::approval {

namespace {

double clampValue(double v, double lo, double hi) {
  if (std::isnan(v)) return lo;
  return std::clamp(v, lo, hi);
}

bool inside(double v, double lo, double hi) { return v >= lo && v <= hi; }  // false for NaN

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

constexpr const char* kFormat = "fescycle.stimulation/1";

}  // namespace

StimulationSettingsEdit clampSettings(const StimulationSettingsEdit& s,
                                      const StimulationBounds& b) {
  StimulationSettingsEdit out = s;
  for (std::size_t c = 0; c < out.current_mA.size(); ++c) {
    out.current_mA[c] = clampValue(s.current_mA[c], 0.0, std::max(0.0, b.max_current_mA[c]));
  }
  out.pulse_width_us = clampValue(s.pulse_width_us, 0.0, b.max_pulse_width_us);
  out.frequency_Hz = clampValue(s.frequency_Hz, b.min_frequency_Hz, b.max_frequency_Hz);
  return out;
}

std::string checkSettings(const StimulationSettingsEdit& s, const StimulationBounds& b) {
  for (std::size_t c = 0; c < s.current_mA.size(); ++c) {
    if (!inside(s.current_mA[c], 0.0, b.max_current_mA[c])) {
      return "current of channel " + std::to_string(c) + " = " + number(s.current_mA[c]) +
             " mA is outside [0, " + number(b.max_current_mA[c]) + "] mA";
    }
  }
  if (!inside(s.pulse_width_us, 0.0, b.max_pulse_width_us)) {
    return "pulse width = " + number(s.pulse_width_us) + " us is outside [0, " +
           number(b.max_pulse_width_us) + "] us";
  }
  if (!inside(s.frequency_Hz, b.min_frequency_Hz, b.max_frequency_Hz)) {
    return "frequency = " + number(s.frequency_Hz) + " Hz is outside [" +
           number(b.min_frequency_Hz) + ", " + number(b.max_frequency_Hz) + "] Hz";
  }
  return {};
}

StimulationSettingsEdit settingsFrom(const session::StimulationSettings& run) {
  StimulationSettingsEdit s;
  s.current_mA = run.max_current_mA;
  s.pulse_width_us = run.pulse_width_us;
  s.frequency_Hz = run.frequency_Hz;
  return s;
}

session::StimulationSettings toRunSettings(const StimulationSettingsEdit& s) {
  session::StimulationSettings run;
  run.max_current_mA = s.current_mA;
  run.pulse_width_us = s.pulse_width_us;
  run.frequency_Hz = s.frequency_Hz;
  return run;
}

std::string describeSettings(const StimulationSettingsEdit& s) {
  const auto text = number;
  std::string currents;
  const bool same = std::all_of(s.current_mA.begin(), s.current_mA.end(),
                                [&](double c) { return c == s.current_mA[0]; });
  if (same) {
    currents = text(s.current_mA[0]);
  } else {
    for (std::size_t c = 0; c < s.current_mA.size(); ++c) {
      if (c > 0) currents.push_back('/');
      currents.append(text(s.current_mA[c]));
    }
  }
  return currents + " mA, " + text(s.pulse_width_us) + " us, " + text(s.frequency_Hz) + " Hz";
}

std::string toJson(const StimulationSettingsEdit& s) {
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  j["current_mA"] = s.current_mA;  // channels: right quadriceps, hamstrings, gluteus, left ...
  j["pulse_width_us"] = s.pulse_width_us;
  j["frequency_Hz"] = s.frequency_Hz;
  return j.dump();
}

Result<StimulationSettingsEdit> parseStimulationSettings(const std::string& json,
                                                         const std::string& where) {
  try {
    const auto j = nlohmann::json::parse(json);
    if (j.at("format") != kFormat) return Error{where + ": format is not " + kFormat};
    StimulationSettingsEdit s;
    s.current_mA = j.at("current_mA").get<std::array<double, session::kStimulationChannels>>();
    s.pulse_width_us = j.at("pulse_width_us").get<double>();
    s.frequency_Hz = j.at("frequency_Hz").get<double>();
    return s;
  } catch (const std::exception& e) {
    return Error{where + ": " + e.what()};
  }
}

}  // namespace fes::approval
