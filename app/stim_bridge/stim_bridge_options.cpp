#include "stim_bridge_options.h"

#include <cmath>
#include <optional>

#include "dds/dds_program.h"
#include "rehastim/rehastim_stimulator.h"

namespace fes::stim_bridge {

std::string parseStimBridgeOptions(int argc, const char* const* argv,
                                   const std::string& resources_dir, StimBridgeOptions* out) {
  using devices::optionNumberIn;
  using devices::optionOutside;
  StimBridgeOptions o;
  const auto bridgeOption = [&o](const std::string& name,
                                 const std::string& value) -> std::optional<std::string> {
    double v = 0.0;
    if (name == "--port") {
      if (value.empty()) return "--port needs a serial device, e.g. /dev/ttyUSB0";
      o.port_path = value;
    } else if (name == "--max-current-mA") {
      if (!optionNumberIn(value, 0.0, devices::kRehaStimMaxCurrent_mA, true, &v))
        return optionOutside(name, value, "in (0, 126] mA");
      o.limits.max_current_mA = v;
    } else if (name == "--max-pulse-width-us") {
      if (!optionNumberIn(value, 0.0, devices::kRehaStimMaxPulseWidth_us, true, &v))
        return optionOutside(name, value, "in (0, 500] us");
      o.limits.max_pulse_width_us = v;
    } else if (name == "--min-frequency-Hz" || name == "--max-frequency-Hz") {
      if (!optionNumberIn(value, 1.0, 100.0, false, &v))
        return optionOutside(name, value, "in [1, 100] Hz");
      (name == "--min-frequency-Hz" ? o.limits.min_frequency_Hz : o.limits.max_frequency_Hz) = v;
    } else if (name == "--lapse-ms") {
      if (!optionNumberIn(value, 30.0, 5000.0, false, &v) || v != std::floor(v))
        return optionOutside(name, value, "an integer in [30, 5000] ms");
      o.limits.lapse_timeout = std::chrono::milliseconds{static_cast<long>(v)};
    } else if (name == "--ack-timeout-ms") {
      if (!optionNumberIn(value, 5.0, 500.0, false, &v) || v != std::floor(v))
        return optionOutside(name, value, "an integer in [5, 500] ms");
      o.ack_timeout = std::chrono::milliseconds{static_cast<long>(v)};
    } else {
      return std::nullopt;
    }
    return std::string{};
  };
  devices::DdsProgramArgs args;
  if (auto e = devices::readDdsProgramArgs(argc, argv, bridgeOption, &args); !e.empty()) return e;
  o.help = args.help;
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
  if (auto e = devices::parseDdsOptions(args.domain, args.profile, resources_dir, &o.dds);
      !e.empty())
    return e;
  if (auto e = devices::validateStimBridgeConfig(o.limits); !e.empty()) return e;
  *out = o;
  return {};
}

}  // namespace fes::stim_bridge
