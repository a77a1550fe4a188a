#pragma once
// The virtual cyclist as a rig a method can run sessions on: the cyclist's sensor,
// clock and assist, and its stimulator behind the safety layer. The rig exposes the layer
// only; the cyclist's raw device is a StimulatorDevice, which no session can take.
// The session clock is simulated as fast as the CPU allows, so the layer runs without the
// wall-clock watchdog (SafetyLayer::startWatchdog): a frozen controller freezes the
// simulated time and with it the stimulation.
#include <memory>
#include <string>

#include "core/result.h"
#include "safety/safety_layer.h"
#include "session/rig_ports.h"
#include "virtual_cyclist/virtual_cyclist.h"

namespace fes::devices {

class VirtualRig final : public session::SessionRig {
 public:
  // `spec`: a profile name or a seed (parseRiderSpec); errors name the allowed values.
  // `limits` are required (limitsFromSettings(settings, ...) for the rider's own); settings
  // that exceed them are refused, naming the field and the limit.
  static Result<std::unique_ptr<VirtualRig>> create(const Setup& measured, const std::string& spec,
                                                    const session::StimulationSettings& settings,
                                                    const SafetyLimits& limits);

  session::RigPorts ports() override;
  void rest(double seconds) override;
  void prepareSession(double start_crank_deg) override;
  bool clearSafetyStop() override;
  std::string describe() const override;
  // The cyclist's saveState, marked with the rider spec: a state restores only into a
  // rig of the same spec.
  std::optional<std::string> saveState() const override;
  bool restoreState(const std::string& state) override;

  SafetyLayer& safety() { return *safety_; }
  // the rider's hidden truth, for tests and the study's report only
  const VirtualCyclist& cyclist() const { return *cyclist_; }
  VirtualCyclist& cyclist() { return *cyclist_; }

 private:
  VirtualRig() = default;
  std::unique_ptr<VirtualCyclist> cyclist_;
  std::unique_ptr<SafetyLayer> safety_;
  std::string spec_;
};

}  // namespace fes::devices
