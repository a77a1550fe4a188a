#pragma once
// The safety layer: the only Stimulator a session is given. It wraps the real (or
// simulated) device and guarantees that nothing outside the configured limits reaches it,
// whatever the controller sends: non-finite, negative or huge values, too fast rises.
// It stops the device and latches on an emergency stop, stale crank data, a stalled crank
// or a device that refuses commands; only an explicit reset() clears the latch.
//
// Threads: send(), check(), reset() and lastSent() on the session thread; emergencyStop(),
// fault() and stopReason() from any thread (lock-free).
#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "core/result.h"
#include "safety/safety_limits.h"
#include "session/rig_ports.h"

namespace fes::devices {

enum class SafetyFault { none, emergency_stop, stale_crank_data, crank_stall, lost_device };
// "" for none, else e.g. "stale crank data"
const char* toString(SafetyFault fault);

class SafetyLayer final : public session::Stimulator {
 public:
  // Fails when the limits are invalid. The references must outlive the layer. When the
  // session clock restarts (a new session), make a new layer or call reset().
  static Result<std::unique_ptr<SafetyLayer>> create(session::Stimulator& device,
                                                     session::CrankSensor& sensor,
                                                     const session::SessionClock& clock,
                                                     const SafetyLimits& limits = {});
  SafetyLayer(const SafetyLayer&) = delete;
  SafetyLayer& operator=(const SafetyLayer&) = delete;

  // Latched: stops the device, returns false. Otherwise checks crank freshness and the
  // stall rule, clamps every channel into the limits (NaN / inf / negative -> 0, no pulse
  // when current or width is 0; a malformed frequency -> no pulses at min_frequency_Hz),
  // applies the rise ramp and forwards. A refusing device -> stopped, "lost device".
  bool send(const session::StimulationCommand& command) override;
  // Any thread: stops the device without latching (a controller's normal "off"); the
  // next send may stimulate again, ramping up from zero. For an emergency, emergencyStop.
  void stopAll() override;
  // Any thread: latches "emergency stop" and stops the device at once, without waiting.
  // A command the session thread is forwarding at that very moment may reach the device
  // just after the stop; send() then stops the device again before it returns.
  void emergencyStop();
  // The stale / stall watchdog without a send (call it when not sending, e.g. while
  // waiting); on a fault it stops and latches. False when latched.
  bool check();
  // Clears the latch; ramps restart from zero and the stall timer from now.
  void reset();

  SafetyFault fault() const { return fault_.load(std::memory_order_acquire); }
  bool latched() const { return fault() != SafetyFault::none; }
  // Stimulator port: the latch's reason ("" while accepting commands).
  std::string stopReason() const override { return toString(fault()); }
  // The command last forwarded to the device (all zero after any stop).
  const session::StimulationCommand& lastSent() const { return last_sent_; }
  // Stimulator port: lastSent(), what the device applies now (session thread).
  std::optional<session::StimulationCommand> lastApplied() const override { return last_sent_; }
  const SafetyLimits& limits() const { return limits_; }

 private:
  SafetyLayer(session::Stimulator& device, session::CrankSensor& sensor,
              const session::SessionClock& clock, const SafetyLimits& limits);
  // the first reason wins; stops the device
  void latch(SafetyFault reason);
  void stopDevice();
  // stale / stall rule at `now` for a device that is (about to be) stimulating or not
  SafetyFault watchdog(double now_s, bool stimulating);
  session::StimulationCommand clamp(const session::StimulationCommand& command, double now_s) const;

  session::Stimulator& device_;
  session::CrankSensor& sensor_;
  const session::SessionClock& clock_;
  SafetyLimits limits_;
  std::atomic<SafetyFault> fault_{SafetyFault::none};
  std::atomic<bool> stopped_{false};  // stopAll() since the last send: ramp from zero
  session::StimulationCommand last_sent_{};
  double last_forward_s_ = 0.0;  // ramp time base
  double armed_s_ = 0.0;         // construction or reset: the age of "no reading yet"
  std::optional<double> stall_since_s_;
};

}  // namespace fes::devices
