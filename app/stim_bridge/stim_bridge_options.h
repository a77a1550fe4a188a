#pragma once
// fescycle-stim-bridge's command line: the serial port, the bus options and the bridge's
// own limits (a command above them is refused and stops stimulation). The limits default
// to conservative values and can only be set inside the RehaStim1's range.
#include <chrono>
#include <string>

#include "dds/dds_options.h"
#include "rehastim/stim_bridge_core.h"

namespace fes::stim_bridge {

struct StimBridgeOptions {
  std::string port_path;  // required
  devices::DdsOptions dds;
  devices::StimBridgeConfig limits = defaultLimits();
  // the device answers in about 2 ms; longer = a lost device (a slow USB adapter: raise it)
  std::chrono::milliseconds ack_timeout{50};
  bool help = false;

  static devices::StimBridgeConfig defaultLimits() {
    devices::StimBridgeConfig c;
    c.max_current_mA = 60.0;  // half the device's 126 mA: a rider's quadriceps need less
    c.max_pulse_width_us = 300.0;
    c.min_frequency_Hz = 20.0;
    c.max_frequency_Hz = 50.0;
    c.lapse_timeout = std::chrono::milliseconds{100};
    return c;
  }
};

inline constexpr const char* kStimBridgeUsage =
    "usage: fescycle-stim-bridge --port DEVICE [options]\n"
    "The Hasomed RehaStim1 (ScienceMode1 on a serial port) behind the FES Cycle device bus:\n"
    "stimulation commands forwarded and repeated every 25 ms, session control honoured (an\n"
    "emergency stop latches until a start), status and heartbeat published. Stimulation\n"
    "stops by itself when the controller's commands lapse or its liveliness is lost, when a\n"
    "command is outside the limits below, and on SIGINT / SIGTERM.\n"
    "  --port DEVICE            the RehaStim1's serial port, e.g. /dev/ttyUSB0 (required)\n"
    "  --max-current-mA X       refuse commands above X mA, (0, 126] (default 60)\n"
    "  --max-pulse-width-us X   refuse commands above X us, (0, 500] (default 300)\n"
    "  --min-frequency-Hz X     refuse stimulating commands below X Hz, [1, 100] (default 20)\n"
    "  --max-frequency-Hz X     refuse stimulating commands above X Hz, [1, 100] (default 50)\n"
    "  --lapse-ms N             stop when no command came for N ms, 30-5000 (default 100)\n"
    "  --ack-timeout-ms N       a device silent this long is lost, 5-500 (default 50)\n";

// "" on success, else one line naming the option, its value and the allowed range.
std::string parseStimBridgeOptions(int argc, const char* const* argv,
                                   const std::string& resources_dir, StimBridgeOptions* out);

}  // namespace fes::stim_bridge
