#include "dds/dds_program.h"

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace fes::devices {
namespace {

std::atomic<bool> g_quit{false};  // lock-free: safe to store from a signal handler
extern "C" void onQuitSignal(int) { g_quit.store(true); }

}  // namespace

std::string ddsProgramResourcesDir(const std::string& source_resources_dir) {
  if (const char* env = std::getenv("FESCYCLE_RESOURCES"); env && *env) return env;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed = exe.parent_path() / "../share/fescycle";
    if (std::filesystem::exists(installed / "dds/loopback.xml", ec)) {
      return std::filesystem::weakly_canonical(installed, ec).string();
    }
  }
  return source_resources_dir;
}

const std::atomic<bool>& quitOnSignal() {
  std::signal(SIGINT, onQuitSignal);
  std::signal(SIGTERM, onQuitSignal);
  return g_quit;
}

std::string readDdsProgramArgs(int argc, const char* const* argv,
                               const DdsProgramOption& program_option, DdsProgramArgs* out) {
  for (int i = 1; i < argc; ++i) {
    const std::string name = argv[i];
    if (name == "--help" || name == "-h") {
      out->help = true;
      continue;
    }
    if (name.rfind("--", 0) != 0) return "unexpected argument '" + name + "' (see --help)";
    if (i + 1 >= argc) return name + " needs a value (see --help)";
    const std::string value = argv[++i];
    if (name == "--domain") {
      out->domain = value;
    } else if (name == "--dds-profile") {
      out->profile = value;
    } else if (const auto taken = program_option(name, value); !taken) {
      return "unknown option " + name + " (see --help)";
    } else if (!taken->empty()) {
      return *taken;
    }
  }
  return {};
}

std::string optionOutside(const std::string& option, const std::string& value,
                          const std::string& allowed) {
  return option + " = '" + value + "' is not " + allowed;
}

bool optionNumberIn(const std::string& text, double lo, double hi, bool lo_open, double* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v) || v > hi) return false;
  if (lo_open ? v <= lo : v < lo) return false;
  *out = v;
  return true;
}

int reportStartFailure(const char* program, const std::string& error,
                       std::initializer_list<const char*> bad_input_options) {
  std::cerr << program << ": " << error << "\n";
  for (const char* option : bad_input_options) {
    if (error.rfind(option, 0) == 0) return 2;
  }
  return 1;
}

}  // namespace fes::devices
