#pragma once
// The transport-independent core of fescycle-stim-bridge: commands from the controller
// in (onCommand, called by the DDS listener), the stimulator out. The RehaStim1 needs a
// continuous stream of updates while it stimulates, so the core's sender thread repeats
// the newest command every update_period; it stops stimulation by itself when the
// controller's commands lapse for longer than lapse_timeout (CommandLapseWatchdog, its own
// thread, calls the device's stopAll()), when the device fails, or when a command is
// outside the bridge's limits (refused whole, never clamped: a controller sending such
// commands is broken), or when told to (stop(): an emergency stop). After any such stop
// nothing is forwarded until rearm(), which also clears the device's fault (the
// `clear_device_fault` given to create(), run on the sender thread: the device's apply()
// thread) so that the fault does not stop the next command again.
//
// Threads: onCommand(), rearm(), status() from any thread, never waiting on device I/O (a
// short mutex; the sender thread does all apply() calls). The sender never repeats a
// command older than lapse_timeout, so a stale command cannot restart stimulation after
// the watchdog's stop; the watchdog's callback stops the device once more after marking
// the lapse, for an apply() that was in flight at the trip.
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/result.h"
#include "safety/command_lapse_watchdog.h"
#include "safety/stimulator_device.h"
#include "session/rig_ports.h"

namespace fes::devices {

struct StimBridgeConfig {
  // Keep-alive while stimulating; 25 ms = one update per period at 40 Hz.
  std::chrono::milliseconds update_period{25};
  // A controller silent this long while stimulating is lost: four missed 25 ms commands.
  std::chrono::milliseconds lapse_timeout{100};
  // The device-side limits: a command above them is refused and stimulation stops.
  double max_current_mA = 126.0;
  double max_pulse_width_us = 500.0;
  double min_frequency_Hz = 10.0;
  double max_frequency_Hz = 100.0;
};
// "" = valid, else one line naming the field, its value and the allowed range.
std::string validateStimBridgeConfig(const StimBridgeConfig& config);

struct StimBridgeStatus {
  bool stimulating = false;  // the last forwarded command has a pulse
  // the command the device took last (all zero after any stop), as commanded: the device
  // rounds it down to its steps
  session::StimulationCommand applied{};
  // why the bridge stopped by itself ("controller lapse: ...", "device fault: ...",
  // "command refused: ..."), "" while forwarding
  std::string stop_reason;
  long commands_received = 0;
  long commands_dropped = 0;  // arrived while stopped, before rearm()
  long applies = 0;           // device apply() calls (new commands and repeats)
  std::optional<std::chrono::steady_clock::duration> last_lapse_latency;  // deadline -> stopped
};

class StimBridgeCore {
 public:
  // `device` must outlive the core. Fails on an invalid config.
  // `clear_device_fault` (optional): e.g. RehaStimStimulator::clearFault.
  static Result<std::unique_ptr<StimBridgeCore>> create(
      StimulatorDevice& device, const StimBridgeConfig& config,
      std::function<void()> clear_device_fault = {});
  ~StimBridgeCore();  // stops the device, joins the threads
  StimBridgeCore(const StimBridgeCore&) = delete;
  StimBridgeCore& operator=(const StimBridgeCore&) = delete;

  void onCommand(const session::StimulationCommand& command);
  // Stops the device now and latches `reason` (kept if already stopped) until rearm().
  void stop(const std::string& reason) { stopBy(reason); }
  // Re-admits the controller after a stop by the bridge (the operator's or the session
  // control's decision); the next stimulating command is forwarded again.
  void rearm();
  StimBridgeStatus status() const;

 private:
  StimBridgeCore(StimulatorDevice& device, const StimBridgeConfig& config,
                 std::function<void()> clear_device_fault);
  void run();
  void stopBy(const std::string& reason);  // under no lock: stops the device, records why
  std::string refusal(const session::StimulationCommand& command) const;

  StimulatorDevice& device_;
  const StimBridgeConfig config_;
  const std::function<void()> clear_device_fault_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<session::StimulationCommand> pending_;  // newest not yet forwarded
  std::chrono::steady_clock::time_point pending_arrived_{};
  session::StimulationCommand current_{};  // last forwarded
  std::chrono::steady_clock::time_point current_arrived_{};
  bool stimulating_ = false;
  bool quit_ = false;
  bool clear_fault_pending_ = false;  // rearm() asked; the sender clears before its next apply
  long stops_ = 0;  // stopBy() calls: an apply() that overlapped one is stopped again
  StimBridgeStatus status_;
  std::unique_ptr<CommandLapseWatchdog> watchdog_;
  std::thread sender_;  // last: started once everything it reads exists
};

}  // namespace fes::devices
