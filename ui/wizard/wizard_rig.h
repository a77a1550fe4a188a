#pragma once
// The rig the wizard rides sessions on: the virtual cyclist, paced to the wall clock, or
// the devices on the Fast DDS bus (DdsWizardRig, dds_wizard_rig.h). A device backend plugs
// in by implementing WizardRig and adding a RigBackend to rigBackends(): the Rig page lists
// the backends, and the rest of the wizard only sees this interface.
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/result.h"
#include "safety/safety_layer.h"
#include "safety/safety_limits.h"
#include "session/rig_ports.h"
#include "setup/setup.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::ui {

class WizardRig : public session::SessionRig {
 public:
  // The rig's safety layer: every stimulation passes it; emergencyStop() is callable from
  // any thread (the GUI thread calls it directly, never through the worker's queue).
  virtual devices::SafetyLayer& safety() = 0;
  // The layer's latch first, always; a bus rig then also tells the devices (DdsWizardRig).
  virtual void emergencyStop() { safety().emergencyStop(); }
  // Sessions in real time (the wall clock paces the ride) or as fast as possible (a
  // rehearsal on the virtual cyclist). Real devices are always real time.
  virtual void setRealTime(bool real_time) = 0;
  [[nodiscard]] virtual bool realTime() const = 0;
  [[nodiscard]] virtual bool isVirtual() const = 0;
};

// The virtual cyclist behind its safety layer, with a session clock that waits for the
// wall clock when real time is on: waitUntil(t) simulates up to t, then sleeps until t
// seconds of wall time have passed since prepareSession(). Switching real time on or off
// takes effect at the next step. A session that starts in real time runs with the
// layer's wall-clock watchdog (kRealTimeWatchdog), as a real rig does; one that starts
// as fast as possible runs without (its simulated time freezes with the controller).
// Everything else forwards to devices::VirtualRig.
class PacedVirtualRig final : public WizardRig {
 public:
  // 10 stimulator updates of 25 ms without a command while stimulating: the controller
  // is frozen. Well above a loaded machine's scheduling jitter on a paced 25-ms loop.
  static constexpr std::chrono::milliseconds kRealTimeWatchdog{250};

  static Result<std::unique_ptr<PacedVirtualRig>> create(
      const Setup& measured, const std::string& spec, const session::StimulationSettings& settings,
      const devices::SafetyLimits& limits);

  session::RigPorts ports() override;
  void rest(double seconds) override { inner_->rest(seconds); }
  void prepareSession(double start_crank_deg) override;
  bool clearSafetyStop() override { return inner_->clearSafetyStop(); }
  std::string describe() const override { return inner_->describe(); }
  // the virtual rider's fatigue and sensor noise, so a resumed run rides on the same rider
  std::optional<std::string> saveState() const override { return inner_->saveState(); }
  bool restoreState(const std::string& state) override { return inner_->restoreState(state); }
  devices::SafetyLayer& safety() override { return inner_->safety(); }
  void setRealTime(bool real_time) override { real_time_.store(real_time); }
  [[nodiscard]] bool realTime() const override { return real_time_.load(); }
  [[nodiscard]] bool isVirtual() const override { return true; }
  devices::VirtualRig& virtualRig() { return *inner_; }

 private:
  class PacedClock final : public session::SessionClock {
   public:
    explicit PacedClock(PacedVirtualRig& rig) : rig_(rig) {}
    double now_s() const override;
    void waitUntil(double time_s) override;
    void restart() { wall_start_ = std::chrono::steady_clock::now(); }

   private:
    PacedVirtualRig& rig_;
    std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();
  };
  PacedVirtualRig() : clock_(*this) {}
  std::unique_ptr<devices::VirtualRig> inner_;
  PacedClock clock_;
  std::atomic<bool> real_time_{true};
};

// One choice on the Rig page.
struct RigBackend {
  std::string id;          // "virtual", "dds"; "devices" (a serial stimulator, not yet)
  std::string label;       // shown (translated by the page)
  bool available = false;  // false: listed, greyed out ("coming")
  std::string why_not;     // shown when unavailable
};
std::vector<RigBackend> rigBackends();

}  // namespace fes::ui
