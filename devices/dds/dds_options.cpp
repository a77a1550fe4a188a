#include "dds/dds_options.h"

#include <charconv>

#include "dds/dds_profile_check.h"

namespace fes::devices {

std::string loopbackProfilePath(const std::string& resources_dir) {
  return resources_dir + "/dds/loopback.xml";
}

std::string parseDdsOptions(const std::optional<std::string>& domain,
                            const std::optional<std::string>& profile,
                            const std::string& resources_dir, DdsOptions* out) {
  DdsOptions parsed;
  if (domain) {
    const char* first = domain->data();
    const char* last = first + domain->size();
    const auto [end, ec] = std::from_chars(first, last, parsed.domain);
    if (domain->empty() || ec != std::errc{} || end != last || parsed.domain < 0 ||
        parsed.domain > kMaxDdsDomain) {
      return "--domain = '" + *domain + "' is not an integer in [0, " +
             std::to_string(kMaxDdsDomain) + "]";
    }
  }
  parsed.profile_path = profile ? *profile : loopbackProfilePath(resources_dir);
  if (std::string problem = checkDdsProfile(parsed.profile_path); !problem.empty()) {
    return problem;
  }
  *out = parsed;
  return {};
}

}  // namespace fes::devices
