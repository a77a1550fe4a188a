#include "wizard/wizard_rig.h"

#include <QtGlobal>
#include <thread>

namespace fes::ui {

Result<std::unique_ptr<PacedVirtualRig>> PacedVirtualRig::create(
    const Setup& measured, const std::string& spec, const session::StimulationSettings& settings,
    const devices::SafetyLimits& limits) {
  auto inner = devices::VirtualRig::create(measured, spec, settings, limits);
  if (!inner) return Error{inner.error()};
  std::unique_ptr<PacedVirtualRig> rig(new PacedVirtualRig());
  rig->inner_ = std::move(inner).value();
  return rig;
}

session::RigPorts PacedVirtualRig::ports() {
  session::RigPorts ports = inner_->ports();
  ports.clock = &clock_;
  return ports;
}

void PacedVirtualRig::prepareSession(double start_crank_deg) {
  inner_->prepareSession(start_crank_deg);
  devices::SafetyLayer& layer = inner_->safety();
  if (real_time_.load()) {
    if (layer.watchdog() == nullptr) (void)layer.startWatchdog(kRealTimeWatchdog);  // > 0
  } else {
    layer.stopWatchdog();
  }
  clock_.restart();
}

double PacedVirtualRig::PacedClock::now_s() const { return rig_.inner_->ports().clock->now_s(); }

void PacedVirtualRig::PacedClock::waitUntil(double time_s) {
  rig_.inner_->ports().clock->waitUntil(time_s);
  if (!rig_.real_time_.load()) {
    // a later switch to real time goes on from here, not from the session's start
    wall_start_ = std::chrono::steady_clock::now() -
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(time_s));
    return;
  }
  std::this_thread::sleep_until(wall_start_ +
                                std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(time_s)));
}

std::vector<RigBackend> rigBackends() {
  // labels in the Rig page's translation context (it shows them with tr())
  return {
      {"virtual",
       QT_TRANSLATE_NOOP("fes::ui::RigPage",
                         "Virtual cyclist (rehearsal, no stimulation of a person)"),
       true, ""},
      {"dds",
       QT_TRANSLATE_NOOP("fes::ui::RigPage",
                         "Devices on the bus (Fast DDS): crank sensor and stimulator"),
       true, ""},
      {"devices",
       QT_TRANSLATE_NOOP("fes::ui::RigPage",
                         "A stimulator on this computer's serial port, without the bus (coming)"),
       false,
       QT_TRANSLATE_NOOP("fes::ui::RigPage",
                         "Not part of this version: start fescycle-stim-bridge for the "
                         "RehaStim1 and choose the devices on the bus.")},
  };
}

}  // namespace fes::ui
