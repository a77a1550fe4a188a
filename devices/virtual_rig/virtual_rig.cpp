#include "virtual_rig/virtual_rig.h"

namespace fes::devices {

Result<std::unique_ptr<VirtualRig>> VirtualRig::create(const Setup& measured,
                                                       const std::string& spec,
                                                       const session::StimulationSettings& settings,
                                                       const SafetyLimits& limits) {
  if (const std::string problem = validateSafetyLimits(limits); !problem.empty()) {
    return Error{problem};
  }
  if (const std::string problem =
          checkSettingsWithinLimits(settings, limits, "stimulation settings");
      !problem.empty()) {
    return Error{problem};
  }
  auto truth = parseRiderSpec(spec);
  if (!truth) return Error{truth.error()};
  auto cyclist = VirtualCyclist::create(measured, truth.value(), settings);
  if (!cyclist) return Error{cyclist.error()};
  std::unique_ptr<VirtualRig> rig(new VirtualRig());
  rig->cyclist_ = std::move(cyclist).value();
  auto safety =
      SafetyLayer::create(rig->cyclist_->device(), *rig->cyclist_, *rig->cyclist_, limits);
  if (!safety) return Error{safety.error()};
  rig->safety_ = std::move(safety).value();
  rig->spec_ = spec;
  return rig;
}

session::RigPorts VirtualRig::ports() {
  return {cyclist_.get(), safety_.get(), cyclist_.get(), cyclist_.get()};
}

void VirtualRig::rest(double seconds) {
  safety_->stopAll();
  cyclist_->rest(seconds);
}

void VirtualRig::prepareSession(double start_crank_deg) {
  cyclist_->startSession(start_crank_deg);
  // the session clock restarted: the layer's time base (ramps, stall timer) with it. A
  // latched stop is not cleared here (an e-stop pressed during the rest must hold); only
  // clearSafetyStop() may clear one, and it refuses an e-stop or a lost device.
  if (!safety_->latched()) safety_->reset();
}

bool VirtualRig::clearSafetyStop() {
  using session::StopCause;
  // a pressed emergency stop is the user's to clear, never the method's, a lost device
  // stays lost and a device's own fault (an electrode off) needs a person; a stall, a
  // stale sensor or a controller lapse ends only that session
  const StopCause fault = safety_->fault();
  if (fault == StopCause::emergency_stop || fault == StopCause::lost_device ||
      fault == StopCause::device_fault) {
    return false;
  }
  safety_->reset();
  return true;
}

std::string VirtualRig::describe() const {
  return "virtual cyclist '" + cyclist_->truth().name + "' (" + spec_ + ")";
}

namespace {
constexpr const char* kSpecLine = "rig virtual ";
}  // namespace

std::optional<std::string> VirtualRig::saveState() const {
  return kSpecLine + spec_ + "\n" + cyclist_->saveState();
}

bool VirtualRig::restoreState(const std::string& state) {
  const std::string head = kSpecLine + spec_ + "\n";
  if (state.compare(0, head.size(), head) != 0) return false;
  return cyclist_->restoreState(state.substr(head.size()));
}

}  // namespace fes::devices
