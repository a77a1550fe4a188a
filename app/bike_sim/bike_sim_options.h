#pragma once
// fescycle-bike-sim's command line: the bus options, the rider, and fault injection on the
// crank stream (what a flaky sensor or network does to it).
#include <cstdint>
#include <optional>
#include <string>

#include "dds/dds_options.h"

namespace fes::bike_sim {

struct CrankFaults {
  double drop_p = 0.0;       // each sample not sent, with this probability
  double duplicate_p = 0.0;  // sent twice
  double reorder_p = 0.0;    // held back and sent after the next one
  double delay_ms = 0.0;     // every sample sent this late
  // from this session time on (seconds since the last prepare, or since start): no more
  // samples (a frozen sensor) / the crank writer deleted (a sensor unplugged)
  std::optional<double> freeze_at_s;
  std::optional<double> disconnect_at_s;
  std::uint64_t seed = 1;
};

struct BikeSimOptions {
  devices::DdsOptions dds;
  std::string rider = "typical";
  std::string setup_path;
  CrankFaults faults;
  std::optional<double> duration_s;  // exit by itself after this long (tests' safety net)
  bool help = false;
};

inline constexpr const char* kBikeSimUsage =
    "usage: fescycle-bike-sim [options]\n"
    "The virtual cyclist behind the FES Cycle device bus, in real time, as a bike and\n"
    "stimulator would appear: crank state at 200 Hz, stimulation commands applied, session\n"
    "control honoured, status and heartbeat published; stimulation stops by itself when the\n"
    "controller's commands lapse for 100 ms.\n"
    "  --rider SPEC        virtual cyclist: typical, weak, spastic, fatigable, model or a seed\n"
    "  --setup FILE        the rig's setup (default: the shipped default setup)\n"
    "  --drop P            drop each crank sample with probability P in [0, 1]\n"
    "  --duplicate P       send a crank sample twice with probability P in [0, 1]\n"
    "  --reorder P         swap a crank sample with the next with probability P in [0, 1]\n"
    "  --delay MS          send every crank sample MS ms late, 0-1000\n"
    "  --freeze-at S       no crank samples from session time S s on (0-86400)\n"
    "  --disconnect-at S   the crank writer leaves the bus at session time S s (0-86400)\n"
    "  --seed N            seed of the fault injection (default 1)\n"
    "  --duration S        exit after S s (default: until SIGINT / SIGTERM)\n";

// One line naming the option, its value and the allowed range on error.
std::string parseBikeSimOptions(int argc, const char* const* argv, const std::string& resources_dir,
                                BikeSimOptions* out);

}  // namespace fes::bike_sim
