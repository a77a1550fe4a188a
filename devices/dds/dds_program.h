#pragma once
// What the FES Cycle DDS programs (fescycle-bike-sim, fescycle-stim-bridge) share around
// their own work: where the shipped resources are, the quit flag SIGINT / SIGTERM set,
// the argument loop (--help, "--name value" pairs, --domain / --dds-profile kept for
// parseDdsOptions), bounded numbers and the start-failure exit.
// Here, not in app/: it is Qt-free and the two programs link fescycle_dds, not app/'s Qt code.
#include <atomic>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>

namespace fes::devices {

// $FESCYCLE_RESOURCES, else the installed share/fescycle next to the binary (when it holds
// dds/loopback.xml), else `source_resources_dir` (a developer build's source tree).
std::string ddsProgramResourcesDir(const std::string& source_resources_dir);

// Installs SIGINT / SIGTERM handlers that set the returned flag (the program's run loop
// polls it and then stops its device and leaves the bus).
const std::atomic<bool>& quitOnSignal();

struct DdsProgramArgs {
  bool help = false;                   // --help or -h seen (the rest is still read)
  std::optional<std::string> domain;   // --domain's text, unchecked
  std::optional<std::string> profile;  // --dds-profile's text, unchecked
};

// A program's own "--name value" option: std::nullopt when `name` is not one of its
// options, "" when taken, else the one-line message naming the option and what is allowed.
using DdsProgramOption =
    std::function<std::optional<std::string>(const std::string& name, const std::string& value)>;

// Reads argv[1..] into `out` and `program_option`. "" on success, else one line: an
// argument that is not an option, an option without its value, an unknown option, or what
// `program_option` said. The first problem wins (in argument order).
std::string readDdsProgramArgs(int argc, const char* const* argv,
                               const DdsProgramOption& program_option, DdsProgramArgs* out);

// "--name = 'value' is not <allowed>": the line for a value out of its range.
std::string optionOutside(const std::string& option, const std::string& value,
                          const std::string& allowed);

// All of `text` a finite number in [lo, hi] (in (lo, hi] when `lo_open`) into *out; false
// otherwise (*out untouched).
bool optionNumberIn(const std::string& text, double lo, double hi, bool lo_open, double* out);

// Prints "<program>: <error>" on stderr and returns the exit code: 2 (bad input) when the
// error starts with one of `bad_input_options` (e.g. "--dds-profile"), else 1 (the bus or
// device could not be reached).
int reportStartFailure(const char* program, const std::string& error,
                       std::initializer_list<const char*> bad_input_options);

}  // namespace fes::devices
