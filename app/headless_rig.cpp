#include "headless_rig.h"

#include "dds/dds_rig.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::app {

Result<std::unique_ptr<HeadlessRig>> HeadlessRig::virtualCyclist(
    const Setup& setup, const std::string& cyclist, const session::StimulationSettings& settings,
    const devices::SafetyLimits& limits) {
  auto rig = devices::VirtualRig::create(setup, cyclist, settings, limits);
  if (!rig) return Error{"--cyclist: " + rig.error()};
  devices::SafetyLayer& layer = rig.value()->safety();
  return std::unique_ptr<HeadlessRig>(new HeadlessRig(std::move(rig).value(), layer));
}

Result<std::unique_ptr<HeadlessRig>> HeadlessRig::dds(const devices::DdsOptions& options,
                                                      const devices::SafetyLimits& limits) {
  auto rig = devices::DdsRig::create(options, limits, std::chrono::milliseconds{10000});
  if (!rig) return Error{rig.error()};
  devices::SafetyLayer& layer = rig.value()->safety();
  return std::unique_ptr<HeadlessRig>(new HeadlessRig(std::move(rig).value(), layer));
}

}  // namespace fes::app
