#pragma once
// The device side of the bus, shared by fescycle-bike-sim and fescycle-stim-bridge: the
// stimulation command and session control readers, the stimulator status and heartbeat
// writers, and the controller's liveliness. The listeners only store and return (the
// newest command in a slot, session control queued in arrival order), except for two
// hooks the owner gives: on_command (the newest command, e.g. the bridge's onCommand that
// never waits) and on_emergency_stop (stops the device at once, before the queue is read).
// Everything else (what a kind of session control means, the latched stop, the lapse
// watchdog) is the owner's, on its own thread.
//
// Threads: the hooks run on Fast DDS's listener thread and must not block; the rest from
// the owner's thread (newestCommand, takeControls, controllerLost from any thread).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/result.h"
#include "dds/dds_bus.h"
#include "dds/latest_sample.h"
#include "device_bus.h"
#include "session/rig_ports.h"

namespace fes::devices {

struct DeviceEndpointHooks {
  std::function<void(const fescycle::msg::StimulationCommand&)> on_command;
  std::function<void()> on_emergency_stop;
};

// What the device reports in its status.
struct DeviceStatusReport {
  session::StimulationCommand applied;
  std::string stop_reason;  // "" while it accepts commands
  bool electrode_fault = false;
  bool connection_fault = false;
  std::uint64_t acknowledged_command = 0;  // sequence_number of the newest command taken
};

class DeviceEndpoint {
 public:
  using Clock = std::chrono::steady_clock;
  using CommandSlot = LatestSample<fescycle::msg::StimulationCommand>;

  // `bus` must outlive the endpoint; `role` is the heartbeat's sender_role ("bike-sim").
  static Result<std::unique_ptr<DeviceEndpoint>> create(DdsBus& bus, std::string role,
                                                        DeviceEndpointHooks hooks = {});
  ~DeviceEndpoint();  // deletes its readers and writers (their listeners are members)
  DeviceEndpoint(const DeviceEndpoint&) = delete;
  DeviceEndpoint& operator=(const DeviceEndpoint&) = delete;

  std::optional<CommandSlot::Stamped> newestCommand() const;
  // Session control received since the last call, in arrival order.
  std::vector<fescycle::msg::SessionControl> takeControls();
  // A controller's command writer was alive once and none is now (liveliness lost).
  bool controllerLost() const;
  int aliveControllers() const;

  // The newest session control honoured, reported in every status from now on.
  void acknowledgeControl(std::uint32_t control_number) { acknowledged_control_ = control_number; }
  void publishStatus(const DeviceStatusReport& report);
  void publishHeartbeat();
  // Status when `changed` or every kStatusPeriod, heartbeat every kHeartbeatPeriod;
  // `report` is called only when a status is due.
  void publishDue(Clock::time_point now, bool changed,
                  const std::function<DeviceStatusReport()>& report);

 private:
  class CommandListener;
  class ControlListener;
  DeviceEndpoint(DdsBus& bus, std::string role, DeviceEndpointHooks hooks);

  DdsBus& bus_;
  const std::string role_;
  std::unique_ptr<CommandListener> command_listener_;
  std::unique_ptr<ControlListener> control_listener_;
  eprosima::fastdds::dds::DataReader* command_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* control_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* status_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* heartbeat_writer_ = nullptr;
  // owner's thread
  std::uint32_t acknowledged_control_ = 0;
  std::uint64_t status_sequence_ = 0;
  std::uint64_t heartbeat_sequence_ = 0;
  Clock::time_point next_status_{};
  Clock::time_point next_heartbeat_{};
};

}  // namespace fes::devices
