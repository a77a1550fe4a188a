#pragma once
// The options every FES Cycle DDS program takes: --domain N (default 0) and
// --dds-profile FILE (default: resources/dds/loopback.xml, this machine only).
#include <optional>
#include <string>

namespace fes::devices {

inline constexpr int kMaxDdsDomain = 232;  // the RTPS port formula's highest domain id

struct DdsOptions {
  int domain = 0;
  std::string profile_path;  // a Fast DDS XML file with participant profile "fescycle_participant"
};

// The shipped loopback profile under `resources_dir`.
std::string loopbackProfilePath(const std::string& resources_dir);

// Checks the two options' texts (nothing = not given) into `out`: the domain an integer in
// [0, 232], the profile a readable file (default: the loopback profile). "" on success,
// else one line naming the option, the value and what is allowed.
std::string parseDdsOptions(const std::optional<std::string>& domain,
                            const std::optional<std::string>& profile,
                            const std::string& resources_dir, DdsOptions* out);

// For --help texts.
inline constexpr const char* kDdsOptionsHelp =
    "  --domain N          DDS domain id, 0-232 (default 0)\n"
    "  --dds-profile FILE  Fast DDS XML profile (default: resources/dds/loopback.xml,\n"
    "                      UDP on 127.0.0.1 only; resources/dds/lan.xml for a LAN)\n";

}  // namespace fes::devices
