#pragma once
// The stim bridge: the device bus (devices/dds/device_endpoint.h) in front of a RehaStim1
// (devices/rehastim): each stimulation command goes from the DDS listener straight into
// the StimBridgeCore (never waiting on the serial port; its sender thread keeps the
// device's update stream going and its watchdog stops the device when commands lapse).
// An emergency stop stops the device from the listener and latches until a start; a
// start re-admits the controller and clears the device's fault. The main loop (every 5 ms)
// honours the rest of the session control, stops stimulation when the controller's
// liveliness is lost, and publishes status (20 Hz and at every change) and heartbeat.
#include <atomic>
#include <memory>

#include "core/result.h"
#include "stim_bridge_options.h"

namespace fes::stim_bridge {

class StimBridge {
 public:
  // Opens the port and joins the bus. Errors start with the option at fault ("--port: ...",
  // "--dds-profile ...") where one is.
  static Result<std::unique_ptr<StimBridge>> create(const StimBridgeOptions& options);
  ~StimBridge();
  // Until `quit` is set; then stimulation is stopped first (the stop byte on the line), a
  // last status says so, and it returns.
  void run(const std::atomic<bool>& quit);

 private:
  struct Impl;
  explicit StimBridge(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fes::stim_bridge
