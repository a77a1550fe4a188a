// fescycle-stim-bridge: the Hasomed RehaStim1 behind the FES Cycle device bus
// (stim_bridge.h). Exit: 0 after SIGINT / SIGTERM (stimulation stopped first), 1 when the
// bus cannot be joined, 2 on bad options or a port that cannot be opened (one line naming
// the option).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "stim_bridge.h"
#include "stim_bridge_options.h"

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
  stim_bridge::StimBridgeOptions options;
  if (const std::string e =
          stim_bridge::parseStimBridgeOptions(argc, argv, resourcesDir(), &options);
      !e.empty()) {
    std::cerr << "fescycle-stim-bridge: " << e << "\n";
    return 2;
  }
  if (options.help) {
    std::cout << stim_bridge::kStimBridgeUsage << devices::kDdsOptionsHelp;
    return 0;
  }
  // before the port is opened: a signal from then on stops stimulation through run()
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  auto bridge = stim_bridge::StimBridge::create(options);
  if (!bridge) {
    std::cerr << "fescycle-stim-bridge: " << bridge.error() << "\n";
    const std::string& e = bridge.error();
    return e.rfind("--dds-profile", 0) == 0 || e.rfind("--port", 0) == 0 ? 2 : 1;
  }
  std::cerr << "fescycle-stim-bridge: RehaStim1 on " << options.port_path << ", DDS domain "
            << options.dds.domain << " (" << options.dds.profile_path << "), pid " << getpid()
            << "\n";
  bridge.value()->run(quit);
  return 0;
}
