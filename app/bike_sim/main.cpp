// fescycle-bike-sim: the virtual cyclist behind the FES Cycle device bus (bike_sim.h).
// Exit: 0 after SIGINT / SIGTERM / --duration, 1 when the bus cannot be joined, 2 on bad
// options (one line naming the option).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "bike_sim.h"
#include "bike_sim_options.h"
#include "setup/setup.h"
#include "virtual_cyclist/rider_truth.h"

namespace {

std::atomic<bool> quit{false};
extern "C" void onSignal(int) { quit.store(true); }

// $FESCYCLE_RESOURCES, the installed share/fescycle next to the binary, or the source tree
std::string resourcesDir() {
  if (const char* env = std::getenv("FESCYCLE_RESOURCES"); env && *env) return env;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path() / "../share/fescycle";
    if (std::filesystem::exists(installed / "dds/loopback.xml", ec)) {
      return std::filesystem::weakly_canonical(installed, ec).string();
    }
  }
  return FES_SOURCE_RESOURCES_DIR;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace fes;
  bike_sim::BikeSimOptions options;
  if (const std::string e = bike_sim::parseBikeSimOptions(argc, argv, resourcesDir(), &options);
      !e.empty()) {
    std::cerr << "fescycle-bike-sim: " << e << "\n";
    return 2;
  }
  if (options.help) {
    std::cout << bike_sim::kBikeSimUsage << devices::kDdsOptionsHelp;
    return 0;
  }
  const auto setup = loadSetup(options.setup_path);
  if (!setup) {
    std::cerr << "fescycle-bike-sim: " << setup.error() << "\n";
    return 2;
  }
  const auto truth = devices::parseRiderSpec(options.rider);
  if (!truth) {
    std::cerr << "fescycle-bike-sim: --rider: " << truth.error() << "\n";
    return 2;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  auto sim = bike_sim::BikeSim::create(options, setup.value(), truth.value());
  if (!sim) {
    std::cerr << "fescycle-bike-sim: " << sim.error() << "\n";
    return sim.error().rfind("--dds-profile", 0) == 0 ? 2 : 1;  // a bad file is bad input
  }
  std::cerr << "fescycle-bike-sim: rider '" << truth->name << "' on DDS domain "
            << options.dds.domain << " (" << options.dds.profile_path << "), pid " << getpid()
            << "\n";
  sim.value()->run(quit);
  return 0;
}
