#include "stim_bridge_options.h"

#include <cmath>
#include <cstdlib>
#include <optional>

#include "rehastim/rehastim_stimulator.h"

namespace fes::stim_bridge {
namespace {

bool numberIn(const std::string& text, double lo, double hi, bool lo_open, double* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v) || v > hi) return false;
  if (lo_open ? v <= lo : v < lo) return false;
  *out = v;
  return true;
}

std::string outside(const std::string& option, const std::string& value, const std::string& range) {
  return option + " = '" + value + "' is not " + range;
}

}  // namespace

std::string parseStimBridgeOptions(int argc, const char* const* argv,
                                   const std::string& resources_dir, StimBridgeOptions* out) {
  StimBridgeOptions o;
  std::optional<std::string> domain;
  std::optional<std::string> profile;
  for (int i = 1; i < argc; ++i) {
    const std::string name = argv[i];
    if (name == "--help" || name == "-h") {
      o.help = true;
      continue;
    }
    if (name.rfind("--", 0) != 0) return "unexpected argument '" + name + "' (see --help)";
    if (i + 1 >= argc) return name + " needs a value (see --help)";
    const std::string value = argv[++i];
    double v = 0.0;
    if (name == "--port") {
      if (value.empty()) return "--port needs a serial device, e.g. /dev/ttyUSB0";
      o.port_path = value;
    } else if (name == "--domain") {
      domain = value;
    } else if (name == "--dds-profile") {
      profile = value;
    } else if (name == "--max-current-mA") {
      if (!numberIn(value, 0.0, devices::kRehaStimMaxCurrent_mA, true, &v))
        return outside(name, value, "in (0, 126] mA");
      o.limits.max_current_mA = v;
    } else if (name == "--max-pulse-width-us") {
      if (!numberIn(value, 0.0, devices::kRehaStimMaxPulseWidth_us, true, &v))
        return outside(name, value, "in (0, 500] us");
      o.limits.max_pulse_width_us = v;
    } else if (name == "--min-frequency-Hz" || name == "--max-frequency-Hz") {
      if (!numberIn(value, 1.0, 100.0, false, &v)) return outside(name, value, "in [1, 100] Hz");
      (name == "--min-frequency-Hz" ? o.limits.min_frequency_Hz : o.limits.max_frequency_Hz) = v;
    } else if (name == "--lapse-ms") {
      if (!numberIn(value, 30.0, 5000.0, false, &v) || v != std::floor(v))
        return outside(name, value, "an integer in [30, 5000] ms");
      o.limits.lapse_timeout = std::chrono::milliseconds{static_cast<long>(v)};
    } else if (name == "--ack-timeout-ms") {
      if (!numberIn(value, 5.0, 500.0, false, &v) || v != std::floor(v))
        return outside(name, value, "an integer in [5, 500] ms");
      o.ack_timeout = std::chrono::milliseconds{static_cast<long>(v)};
    } else {
      return "unknown option " + name + " (see --help)";
    }
  }
  if (o.help) {
    *out = o;
    return {};
  }
  if (o.port_path.empty()) return "--port DEVICE is required (the RehaStim1's serial port)";
  if (o.limits.min_frequency_Hz > o.limits.max_frequency_Hz) {
    return "--min-frequency-Hz must not be above --max-frequency-Hz (" +
           std::to_string(o.limits.min_frequency_Hz) + " > " +
           std::to_string(o.limits.max_frequency_Hz) + " Hz)";
  }
  if (auto e = devices::parseDdsOptions(domain, profile, resources_dir, &o.dds); !e.empty())
    return e;
  if (auto e = devices::validateStimBridgeConfig(o.limits); !e.empty()) return e;
  *out = o;
  return {};
}

}  // namespace fes::stim_bridge
