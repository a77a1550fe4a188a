#pragma once
// The safety layer: the only Stimulator a session is given. It wraps the raw device (a
// StimulatorDevice, deliberately not a session::Stimulator) and guarantees that nothing
// outside the configured limits reaches it, whatever the controller sends: non-finite,
// negative or huge values, too much charge per pulse, too fast rises.
// It stops the device and latches on an emergency stop, stale crank data, a stalled crank,
// a device that refuses commands or reports a fault, or (with startWatchdog) a controller
// that stops sending; only an explicit reset() clears the latch.
// The latched fault is the engine's session::StopCause (its toString is the text of the
// stop reason). The layer latches only these six causes:
//   emergency_stop    emergencyStop(), or the device reporting kDeviceEmergencyStop
//   stale_crank_data  no usable crank reading within limits.stale_sensor_timeout_s
//   crank_stall       stimulating below limits.stall_cadence_rpm for limits.stall_time_s
//   lost_device       the device refused a command (apply() false)
//   device_fault      the device reported a fault of its own (deviceFault())
//   controller_lapse  startWatchdog's watchdog: no command for longer than its timeout
// It never latches refused or cancelled: the session runner sets those (a stimulator that
// refused without a cause, a cancellation with no safety stop in force).
//
// Threads: send(), check(), reset(), startWatchdog() and lastSent() on the session thread;
// emergencyStop() and fault() from any thread (lock-free); stopReason() from any thread
// (a short mutex around the fault's text).
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/result.h"
#include "safety/command_lapse_watchdog.h"
#include "safety/safety_limits.h"
#include "safety/stimulator_device.h"
#include "session/rig_ports.h"
#include "session/stop_cause.h"

namespace fes::devices {

class SafetyLayer final : public session::Stimulator {
 public:
  // Fails when the limits are invalid. Required: the rider's limits (limitsFromSettings),
  // never the device's range by default. The references must outlive the layer. When the
  // session clock restarts (a new session), make a new layer or call reset().
  static Result<std::unique_ptr<SafetyLayer>> create(StimulatorDevice& device,
                                                     session::CrankSensor& sensor,
                                                     const session::SessionClock& clock,
                                                     const SafetyLimits& limits);
  ~SafetyLayer() override;
  SafetyLayer(const SafetyLayer&) = delete;
  SafetyLayer& operator=(const SafetyLayer&) = delete;

  // Latched: stops the device, returns false. Otherwise checks crank freshness and the
  // stall rule and the device's own fault, clamps every channel into the limits (NaN / inf
  // / negative -> 0, no pulse when current or width is 0; current scaled down to the
  // charge-per-pulse limit; a malformed frequency -> no pulses at min_frequency_Hz),
  // applies the rise ramp and forwards. A refusing device -> stopped, "lost device".
  bool send(const session::StimulationCommand& command) override;
  // Any thread: stops the device without latching (a controller's normal "off"); the
  // next send may stimulate again, ramping up from zero. For an emergency, emergencyStop.
  void stopAll() override;
  // Any thread: latches "emergency stop" and stops the device at once, without waiting.
  // A command the session thread is forwarding at that very moment may reach the device
  // just after the stop; send() then stops the device again before it returns.
  // `cause`, when given, is recorded with it: "emergency stop: interrupted by SIGINT".
  void emergencyStop(const std::string& cause = {});
  // The stale / stall watchdog without a send (call it when not sending, e.g. while
  // waiting); on a fault it stops and latches. False when latched.
  bool check();
  // Clears the latch; ramps restart from zero and the stall timer from now; rearms the
  // watchdog.
  void reset();
  // Real-time rigs only (wall-clock session time: DDS devices, the wizard's paced rig):
  // an independent thread stops the device and latches "controller lapse" when no send()
  // or check() came for longer than `timeout` while the last command stimulated. Not for a
  // rig whose session clock is simulated as fast as the CPU allows: there simulated time
  // freezes with the controller, so a stalled loop applies no stimulation, while a busy
  // loaded machine would trip it on wall time and make deterministic runs differ. Calling
  // it again replaces the watchdog with one of the new timeout. Fails on timeout <= 0.
  Result<bool> startWatchdog(std::chrono::milliseconds timeout);
  void stopWatchdog() { lapse_watchdog_.reset(); }
  // the running watchdog, or null
  const CommandLapseWatchdog* watchdog() const { return lapse_watchdog_.get(); }

  // none while accepting commands, else the latched cause (one of the six above)
  session::StopCause fault() const { return fault_.load(std::memory_order_acquire); }
  // Any thread: when the latch in force stopped the device (steady clock, right after the
  // device's stop returned); nothing while not latched. For measuring fault-to-off times.
  std::optional<std::chrono::steady_clock::time_point> latchedAt() const;
  bool latched() const { return fault() != session::StopCause::none; }
  // Stimulator port: the latch's reason ("" while accepting commands), with the device's
  // or watchdog's text for those faults ("device fault: electrode off").
  std::string stopReason() const override;
  // Stimulator port: the latched fault (none while accepting).
  session::StopCause stopCause() const override { return fault(); }
  // The command last forwarded to the device (all zero after any stop).
  const session::StimulationCommand& lastSent() const { return last_sent_; }
  // Stimulator port: lastSent(), what the device applies now (session thread).
  std::optional<session::StimulationCommand> lastApplied() const override { return last_sent_; }
  const SafetyLimits& limits() const { return limits_; }

 private:
  SafetyLayer(StimulatorDevice& device, session::CrankSensor& sensor,
              const session::SessionClock& clock, const SafetyLimits& limits);
  // stops the device first, then records the reason (the first one wins)
  void latch(session::StopCause reason, const std::string& detail = {});
  // the device's own fault, latched; true when there is one
  bool deviceFaulted();
  // tells the watchdog (if any) that the controller is alive
  void controllerAlive(bool stimulating);
  void stopDevice();
  // stale / stall rule at `now` for a device that is (about to be) stimulating or not
  // (stale_crank_data, crank_stall or none)
  session::StopCause watchdog(double now_s, bool stimulating);
  session::StimulationCommand clamp(const session::StimulationCommand& command, double now_s) const;

  StimulatorDevice& device_;
  session::CrankSensor& sensor_;
  const session::SessionClock& clock_;
  SafetyLimits limits_;
  std::atomic<session::StopCause> fault_{session::StopCause::none};
  std::atomic<bool> stopped_{false};  // stopAll() since the last send: ramp from zero
  session::StimulationCommand last_sent_{};
  double last_forward_s_ = 0.0;  // ramp time base
  double armed_s_ = 0.0;         // construction or reset: the age of "no reading yet"
  std::optional<double> stall_since_s_;
  mutable std::mutex detail_mutex_;
  std::string fault_detail_;  // the latched fault's text, under detail_mutex_
  std::atomic<std::chrono::steady_clock::rep> latched_at_ns_{0};  // 0: not latched
  // last: destroyed (its thread joined) before anything its callback touches
  std::unique_ptr<CommandLapseWatchdog> lapse_watchdog_;
};

}  // namespace fes::devices
