#include "bike_sim_options.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string_view>

namespace fes::bike_sim {
namespace {

bool numberIn(const std::string& text, double lo, double hi, double* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v) || v < lo || v > hi) return false;
  *out = v;
  return true;
}

std::string outside(const std::string& option, const std::string& value, const std::string& range) {
  return option + " = '" + value + "' is not " + range;
}

}  // namespace

std::string parseBikeSimOptions(int argc, const char* const* argv, const std::string& resources_dir,
                                BikeSimOptions* out) {
  BikeSimOptions o;
  o.setup_path = resources_dir + "/setups/default.json";
  std::optional<std::string> domain;
  std::optional<std::string> profile;
  for (int i = 1; i < argc; ++i) {
    const std::string name = argv[i];
    if (name == "--help" || name == "-h") {
      o.help = true;
      continue;
    }
    if (name.rfind("--", 0) != 0) return "unexpected argument '" + name + "' (see --help)";
    if (i + 1 >= argc) return name + " needs a value (see --help)";
    const std::string value = argv[++i];
    double v = 0.0;
    if (name == "--domain") {
      domain = value;
    } else if (name == "--dds-profile") {
      profile = value;
    } else if (name == "--rider") {
      o.rider = value;
    } else if (name == "--setup") {
      o.setup_path = value;
    } else if (name == "--drop" || name == "--duplicate" || name == "--reorder") {
      if (!numberIn(value, 0.0, 1.0, &v)) return outside(name, value, "a probability in [0, 1]");
      (name == "--drop"        ? o.faults.drop_p
       : name == "--duplicate" ? o.faults.duplicate_p
                               : o.faults.reorder_p) = v;
    } else if (name == "--delay") {
      if (!numberIn(value, 0.0, 1000.0, &v)) return outside(name, value, "in [0, 1000] ms");
      o.faults.delay_ms = v;
    } else if (name == "--freeze-at" || name == "--disconnect-at") {
      if (!numberIn(value, 0.0, 86400.0, &v)) return outside(name, value, "in [0, 86400] s");
      (name == "--freeze-at" ? o.faults.freeze_at_s : o.faults.disconnect_at_s) = v;
    } else if (name == "--duration") {
      if (!numberIn(value, 0.1, 86400.0, &v)) return outside(name, value, "in [0.1, 86400] s");
      o.duration_s = v;
    } else if (name == "--seed") {
      const auto [end, ec] =
          std::from_chars(value.data(), value.data() + value.size(), o.faults.seed);
      if (value.empty() || ec != std::errc{} || end != value.data() + value.size()) {
        return outside(name, value, "an integer in [0, 2^64)");
      }
    } else {
      return "unknown option " + name + " (see --help)";
    }
  }
  if (auto e = devices::parseDdsOptions(domain, profile, resources_dir, &o.dds); !e.empty())
    return e;
  *out = o;
  return {};
}

}  // namespace fes::bike_sim
