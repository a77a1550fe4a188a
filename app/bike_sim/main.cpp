// fescycle-bike-sim: the virtual cyclist behind the FES Cycle device bus (bike_sim.h).
// Exit: 0 after SIGINT / SIGTERM / --duration, 1 when the bus cannot be joined, 2 on bad
// options (one line naming the option).
#include <unistd.h>

#include <iostream>

#include "bike_sim.h"
#include "bike_sim_options.h"
#include "dds/dds_program.h"
#include "safety/real_time_thread.h"
#include "setup/setup.h"
#include "virtual_cyclist/rider_truth.h"

int main(int argc, char** argv) {
  using namespace fes;
  constexpr const char* kProgram = "fescycle-bike-sim";
  bike_sim::BikeSimOptions options;
  if (const std::string e = bike_sim::parseBikeSimOptions(
          argc, argv, devices::ddsProgramResourcesDir(FES_SOURCE_RESOURCES_DIR), &options);
      !e.empty()) {
    std::cerr << kProgram << ": " << e << "\n";
    return 2;
  }
  if (options.help) {
    std::cout << bike_sim::kBikeSimUsage << devices::kDdsOptionsHelp;
    return 0;
  }
  const auto setup = loadSetup(options.setup_path);
  if (!setup) {
    std::cerr << kProgram << ": " << setup.error() << "\n";
    return 2;
  }
  const auto truth = devices::parseRiderSpec(options.rider);
  if (!truth) {
    std::cerr << kProgram << ": --rider: " << truth.error() << "\n";
    return 2;
  }
  const std::atomic<bool>& quit = devices::quitOnSignal();
  auto sim = bike_sim::BikeSim::create(options, setup.value(), truth.value());
  if (!sim) return devices::reportStartFailure(kProgram, sim.error(), {"--dds-profile"});
  // the 200-Hz crank stream is the controller's deadline: it must not wait for a core
  const devices::RealTimeThreadScope real_time(devices::kSessionLoopPriority);
  std::cerr << kProgram << ": rider '" << truth->name << "' on DDS domain " << options.dds.domain
            << " (" << options.dds.profile_path << "), pid " << getpid() << ", "
            << real_time.description() << "\n";
  sim.value()->run(quit);
  return 0;
}
