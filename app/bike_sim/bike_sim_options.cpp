#include "bike_sim_options.h"

#include <charconv>
#include <optional>

#include "dds/dds_program.h"

namespace fes::bike_sim {

std::string parseBikeSimOptions(int argc, const char* const* argv, const std::string& resources_dir,
                                BikeSimOptions* out) {
  using devices::optionNumberIn;
  using devices::optionOutside;
  BikeSimOptions o;
  o.setup_path = resources_dir + "/setups/default.json";
  const auto bikeOption = [&o](const std::string& name,
                               const std::string& value) -> std::optional<std::string> {
    double v = 0.0;
    if (name == "--rider") {
      o.rider = value;
    } else if (name == "--setup") {
      o.setup_path = value;
    } else if (name == "--drop" || name == "--duplicate" || name == "--reorder") {
      if (!optionNumberIn(value, 0.0, 1.0, false, &v))
        return optionOutside(name, value, "a probability in [0, 1]");
      (name == "--drop"        ? o.faults.drop_p
       : name == "--duplicate" ? o.faults.duplicate_p
                               : o.faults.reorder_p) = v;
    } else if (name == "--delay") {
      if (!optionNumberIn(value, 0.0, 1000.0, false, &v))
        return optionOutside(name, value, "in [0, 1000] ms");
      o.faults.delay_ms = v;
    } else if (name == "--freeze-at" || name == "--disconnect-at") {
      if (!optionNumberIn(value, 0.0, 86400.0, false, &v))
        return optionOutside(name, value, "in [0, 86400] s");
      (name == "--freeze-at" ? o.faults.freeze_at_s : o.faults.disconnect_at_s) = v;
    } else if (name == "--duration") {
      if (!optionNumberIn(value, 0.1, 86400.0, false, &v))
        return optionOutside(name, value, "in [0.1, 86400] s");
      o.duration_s = v;
    } else if (name == "--seed") {
      const auto [end, ec] =
          std::from_chars(value.data(), value.data() + value.size(), o.faults.seed);
      if (value.empty() || ec != std::errc{} || end != value.data() + value.size()) {
        return optionOutside(name, value, "an integer in [0, 2^64)");
      }
    } else {
      return std::nullopt;
    }
    return std::string{};
  };
  devices::DdsProgramArgs args;
  if (auto e = devices::readDdsProgramArgs(argc, argv, bikeOption, &args); !e.empty()) return e;
  o.help = args.help;
  if (auto e = devices::parseDdsOptions(args.domain, args.profile, resources_dir, &o.dds);
      !e.empty())
    return e;
  *out = o;
  return {};
}

}  // namespace fes::bike_sim
