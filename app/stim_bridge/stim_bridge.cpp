#include "stim_bridge.h"

#include <chrono>
#include <thread>
#include <vector>

#include "dds/bus_messages.h"
#include "dds/dds_bus.h"
#include "dds/device_endpoint.h"
#include "rehastim/rehastim_stimulator.h"
#include "rehastim/stim_bridge_core.h"

namespace fes::stim_bridge {
namespace msg = fescycle::msg;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::chrono::milliseconds kLoopPeriod{5};
const char* const kEmergencyStop = "emergency stop";

// ScienceMode1 reports no electrode state: an error acknowledgement, a timeout or a port
// error is the device (or its cable) failing; a command it cannot run is neither.
bool isConnectionFault(const std::string& device_fault) {
  return !device_fault.empty() && device_fault.find(": command refused") == std::string::npos;
}

}  // namespace

// Destruction in reverse: the endpoint (its listeners call the core) first, then the bus,
// then the core (joins its threads, stops the device), then the device.
struct StimBridge::Impl {
  std::unique_ptr<devices::RehaStimStimulator> device;
  std::unique_ptr<devices::StimBridgeCore> core;
  std::unique_ptr<devices::DdsBus> bus;
  std::unique_ptr<devices::DeviceEndpoint> endpoint;
  std::atomic<std::uint64_t> newest_command{0};  // sequence_number, from the listener

  void handle(const std::vector<msg::SessionControl>& controls);
  devices::DeviceStatusReport report() const;
};

void StimBridge::Impl::handle(const std::vector<msg::SessionControl>& controls) {
  for (size_t i = 0; i < controls.size(); ++i) {
    const msg::SessionControl& control = controls[i];
    switch (control.kind()) {
      case msg::SESSION_START: {
        // a start followed by an emergency stop in the same batch must not re-admit the
        // controller in between
        bool estop_later = false;
        for (size_t j = i + 1; j < controls.size(); ++j)
          estop_later = estop_later || controls[j].kind() == msg::SESSION_EMERGENCY_STOP;
        if (!estop_later) core->rearm();  // also clears the device's fault
        break;
      }
      case msg::SESSION_STOP:
      case msg::SESSION_PREPARE:
      case msg::SESSION_REST:
        // stimulation off, not latched: the next command applies again
        core->onCommand(session::StimulationCommand{});
        break;
      case msg::SESSION_EMERGENCY_STOP:
        core->stop(kEmergencyStop);  // the listener already did; kept for the order
        break;
      default:
        continue;  // unknown kind: not acknowledged
    }
    endpoint->acknowledgeControl(control.control_number());
  }
}

devices::DeviceStatusReport StimBridge::Impl::report() const {
  const devices::StimBridgeStatus status = core->status();
  const std::string fault = device->deviceFault();
  devices::DeviceStatusReport r;
  // what the device puts out: the command rounded down to its steps
  r.applied.frequency_Hz = status.applied.frequency_Hz;
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    if (const auto pulse = devices::toDevicePulse(status.applied.channels[c])) {
      r.applied.channels[c] = {static_cast<double>(pulse->current_mA),
                               static_cast<double>(pulse->pulse_width_us)};
    }
  }
  r.stop_reason = !status.stop_reason.empty() ? status.stop_reason : fault;
  r.electrode_fault = false;
  r.connection_fault = isConnectionFault(fault);
  r.acknowledged_command = newest_command.load(std::memory_order_acquire);
  return r;
}

StimBridge::StimBridge(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StimBridge::~StimBridge() = default;

Result<std::unique_ptr<StimBridge>> StimBridge::create(const StimBridgeOptions& options) {
  auto impl = std::make_unique<Impl>();
  devices::RehaStimConfig device_config;
  device_config.port_path = options.port_path;
  device_config.ack_timeout = options.ack_timeout;
  auto device = devices::RehaStimStimulator::open(device_config);
  if (!device) return Error{"--port: " + device.error()};
  impl->device = std::move(device).value();
  devices::RehaStimStimulator& stimulator = *impl->device;
  // a start must clear the device's fault too, or the next command latches it again
  auto core = devices::StimBridgeCore::create(stimulator, options.limits,
                                              [&stimulator] { stimulator.clearFault(); });
  if (!core) return Error{core.error()};
  impl->core = std::move(core).value();
  auto bus = devices::DdsBus::create(options.dds);
  if (!bus) return Error{bus.error()};
  impl->bus = std::move(bus).value();
  Impl& s = *impl;
  auto endpoint = devices::DeviceEndpoint::create(
      *s.bus, "stim-bridge",
      {.on_command =
           [&s](const msg::StimulationCommand& command) {
             s.newest_command.store(command.sequence_number(), std::memory_order_release);
             s.core->onCommand(devices::fromMessage(command));  // never waits
           },
       .on_emergency_stop = [&s] { s.core->stop(kEmergencyStop); }});
  if (!endpoint) return Error{endpoint.error()};
  impl->endpoint = std::move(endpoint).value();
  return std::unique_ptr<StimBridge>(new StimBridge(std::move(impl)));
}

void StimBridge::run(const std::atomic<bool>& quit) {
  Impl& s = *impl_;
  devices::DeviceStatusReport last = s.report();
  auto next = Clock::now();
  while (!quit.load(std::memory_order_acquire)) {
    next += kLoopPeriod;
    std::this_thread::sleep_until(next);
    const auto now = Clock::now();
    if (now - next > kLoopPeriod * 10) next = now;  // a loaded machine: no burst
    s.handle(s.endpoint->takeControls());
    if (s.endpoint->controllerLost() && s.core->status().stimulating) {
      s.core->stop("controller lost");
    }
    const devices::DeviceStatusReport r = s.report();
    const bool changed = !(r.applied == last.applied) || r.stop_reason != last.stop_reason ||
                         r.connection_fault != last.connection_fault;
    last = r;
    s.endpoint->publishDue(now, changed, [&r] { return r; });
  }
  // leaving: stimulation off first, and said so
  s.core->stop("bridge shut down");
  s.endpoint->publishStatus(s.report());
}

}  // namespace fes::stim_bridge
