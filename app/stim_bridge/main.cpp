// fescycle-stim-bridge: the Hasomed RehaStim1 behind the FES Cycle device bus
// (stim_bridge.h). Exit: 0 after SIGINT / SIGTERM (stimulation stopped first), 1 when the
// bus cannot be joined, 2 on bad options or a port that cannot be opened (one line naming
// the option).
#include <unistd.h>

#include <iostream>

#include "dds/dds_program.h"
#include "stim_bridge.h"
#include "stim_bridge_options.h"

int main(int argc, char** argv) {
  using namespace fes;
  constexpr const char* kProgram = "fescycle-stim-bridge";
  stim_bridge::StimBridgeOptions options;
  if (const std::string e = stim_bridge::parseStimBridgeOptions(
          argc, argv, devices::ddsProgramResourcesDir(FES_SOURCE_RESOURCES_DIR), &options);
      !e.empty()) {
    std::cerr << kProgram << ": " << e << "\n";
    return 2;
  }
  if (options.help) {
    std::cout << stim_bridge::kStimBridgeUsage << devices::kDdsOptionsHelp;
    return 0;
  }
  // before the port is opened: a signal from then on stops stimulation through run()
  const std::atomic<bool>& quit = devices::quitOnSignal();
  auto bridge = stim_bridge::StimBridge::create(options);
  if (!bridge) {
    return devices::reportStartFailure(kProgram, bridge.error(), {"--dds-profile", "--port"});
  }
  std::cerr << kProgram << ": RehaStim1 on " << options.port_path << ", DDS domain "
            << options.dds.domain << " (" << options.dds.profile_path << "), pid " << getpid()
            << "\n";
  bridge.value()->run(quit);
  return 0;
}
