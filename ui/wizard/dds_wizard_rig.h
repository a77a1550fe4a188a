#pragma once
// The devices on the Fast DDS bus as the wizard's rig: a devices::DdsRig opened without
// waiting (its discovery goes on in DDS's own threads; the Rig page polls discoveryStatus()
// on a QTimer, the listeners never touch a widget), the safety layer around the DDS
// stimulator as safety(), always real time. The emergency stop latches the layer first,
// then publishes the stop on the bus for every device.
#include <QString>
#include <memory>

#include "dds/dds_options.h"
#include "dds/dds_rig.h"
#include "wizard/wizard_rig.h"

namespace fes::ui {

// What the Rig page shows about the bus, in a home user's words.
struct DdsDiscoveryStatus {
  bool crank_sensor = false;  // a live crank writer (the bike)
  bool stimulator = false;    // a stimulator that listens and reports its status
  bool heartbeat = false;     // the rig side's heartbeat within the last second
  QString text;               // one line per device (rich text)
  QString missing;            // what to do, "" when everything is found
  [[nodiscard]] bool ready() const { return crank_sensor && stimulator && heartbeat; }
};
// The status of `d` on `domain`.
DdsDiscoveryStatus describeDiscovery(const devices::DdsDiscovery& d, int domain);

class DdsWizardRig final : public WizardRig {
 public:
  // Opens the bus (a participant on the domain; fails on a bad profile file), no waiting.
  static Result<std::unique_ptr<DdsWizardRig>> open(const devices::DdsOptions& options,
                                                    const devices::SafetyLimits& limits);

  session::RigPorts ports() override { return rig_->ports(); }
  void rest(double seconds) override { rig_->rest(seconds); }
  void prepareSession(double start_crank_deg) override { rig_->prepareSession(start_crank_deg); }
  bool clearSafetyStop() override { return rig_->clearSafetyStop(); }
  std::string describe() const override { return rig_->describe(); }
  devices::SafetyLayer& safety() override { return rig_->safety(); }
  // GUI thread: the layer's latch (lock-free), then one non-blocking write on the bus
  void emergencyStop() override { rig_->emergencyStop(); }
  void setRealTime(bool) override {}  // devices ride in real time, always
  [[nodiscard]] bool realTime() const override { return true; }
  [[nodiscard]] bool isVirtual() const override { return false; }

  [[nodiscard]] DdsDiscoveryStatus discoveryStatus() const;
  [[nodiscard]] const devices::DdsOptions& options() const { return options_; }
  [[nodiscard]] const devices::SafetyLimits& limits() const { return rig_->safety().limits(); }
  devices::DdsRig& ddsRig() { return *rig_; }

 private:
  DdsWizardRig(std::unique_ptr<devices::DdsRig> rig, devices::DdsOptions options)
      : rig_(std::move(rig)), options_(std::move(options)) {}
  std::unique_ptr<devices::DdsRig> rig_;
  devices::DdsOptions options_;
};

}  // namespace fes::ui
