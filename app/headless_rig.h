#pragma once
// The rig `fescycle --headless` runs its sessions on (--devices): the in-process virtual
// cyclist, or whatever bike and stimulator answer on the DDS device bus. Either way a
// SessionRig whose stimulator port is the safety layer, reachable as safety().
#include <memory>
#include <optional>
#include <string>

#include "core/result.h"
#include "dds/dds_options.h"
#include "safety/safety_layer.h"
#include "session/rig_ports.h"
#include "setup/setup.h"

namespace fes::devices {
class DdsRig;
}

namespace fes::app {

class HeadlessRig final : public session::SessionRig {
 public:
  // `cyclist`: the virtual cyclist's spec (errors start with "--cyclist: ").
  static Result<std::unique_ptr<HeadlessRig>> virtualCyclist(
      const Setup& setup, const std::string& cyclist, const session::StimulationSettings& settings,
      const devices::SafetyLimits& limits);
  // Waits up to 10 s for a bike and a stimulator on the bus (errors start with "DDS").
  static Result<std::unique_ptr<HeadlessRig>> dds(const devices::DdsOptions& options,
                                                  const devices::SafetyLimits& limits);

  session::RigPorts ports() override { return rig_->ports(); }
  void rest(double seconds) override { rig_->rest(seconds); }
  void prepareSession(double start_crank_deg) override { rig_->prepareSession(start_crank_deg); }
  bool clearSafetyStop() override { return rig_->clearSafetyStop(); }
  std::string describe() const override { return rig_->describe(); }
  std::optional<std::string> saveState() const override { return rig_->saveState(); }
  bool restoreState(const std::string& state) override { return rig_->restoreState(state); }
  devices::SafetyLayer& safety() { return *layer_; }
  const devices::SafetyLayer& safety() const { return *layer_; }
  // Sessions on it run in real time against devices (the bus), not in simulated time.
  bool realTime() const { return dds_ != nullptr; }

  // How fast a latched stop turned the channels off: from the fault's onset as this side
  // saw it (stale crank data: the last crank sample that arrived fresh, or the session's
  // start when none did; a device fault: the stimulator's last status) to the latch that
  // stopped the device. Nothing when not latched or the rig cannot say (virtual cyclist).
  struct StopTiming {
    double onset_to_off_ms = 0.0;
    // what the time is counted from: a literal ("the last crank sample that arrived fresh", ...)
    const char* onset = "";
  };
  std::optional<StopTiming> stopTiming() const;
  // The crank stream as received (DDS): "crank samples received 2143, late 0, ..."; "" else.
  std::string busState() const;

 private:
  HeadlessRig(std::unique_ptr<session::SessionRig> rig, devices::SafetyLayer& layer,
              devices::DdsRig* dds = nullptr)
      : rig_(std::move(rig)), layer_(&layer), dds_(dds) {}
  std::unique_ptr<session::SessionRig> rig_;
  devices::SafetyLayer* layer_;
  devices::DdsRig* dds_;  // the rig_ when it is on the bus
};

}  // namespace fes::app
