#include "dds/device_endpoint.h"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <mutex>
#include <utility>
#include <vector>

#include "dds/bus_messages.h"

namespace fes::devices {
namespace dds = eprosima::fastdds::dds;
namespace msg = fescycle::msg;

class DeviceEndpoint::CommandListener final : public dds::DataReaderListener {
 public:
  explicit CommandListener(std::function<void(const msg::StimulationCommand&)> on_command)
      : on_command_(std::move(on_command)) {}
  void on_data_available(dds::DataReader* reader) override {
    msg::StimulationCommand command;
    dds::SampleInfo info;
    while (reader->take_next_sample(&command, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      latest.store(command, Clock::now());
      if (on_command_) on_command_(command);
    }
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) override {
    if (s.alive_count > 0) seen.store(true, std::memory_order_release);
    alive_writers.store(s.alive_count, std::memory_order_release);
  }
  CommandSlot latest;
  std::atomic<int> alive_writers{0};
  std::atomic<bool> seen{false};

 private:
  const std::function<void(const msg::StimulationCommand&)> on_command_;
};

// An emergency stop also stops the device right here, before the queue is read.
class DeviceEndpoint::ControlListener final : public dds::DataReaderListener {
 public:
  explicit ControlListener(std::function<void()> on_emergency_stop)
      : on_emergency_stop_(std::move(on_emergency_stop)) {}
  void on_data_available(dds::DataReader* reader) override {
    msg::SessionControl control;
    dds::SampleInfo info;
    while (reader->take_next_sample(&control, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (control.kind() == msg::SESSION_EMERGENCY_STOP && on_emergency_stop_) {
        on_emergency_stop_();
      }
      const std::lock_guard lock(mutex_);
      pending_.push_back(control);
    }
  }
  std::vector<msg::SessionControl> drain() {
    const std::lock_guard lock(mutex_);
    std::vector<msg::SessionControl> out;
    out.swap(pending_);
    return out;
  }

 private:
  const std::function<void()> on_emergency_stop_;
  std::mutex mutex_;
  std::vector<msg::SessionControl> pending_;
};

DeviceEndpoint::DeviceEndpoint(DdsBus& bus, std::string role, DeviceEndpointHooks hooks)
    : bus_(bus),
      role_(std::move(role)),
      command_listener_(std::make_unique<CommandListener>(std::move(hooks.on_command))),
      control_listener_(std::make_unique<ControlListener>(std::move(hooks.on_emergency_stop))) {}

Result<std::unique_ptr<DeviceEndpoint>> DeviceEndpoint::create(DdsBus& bus, std::string role,
                                                               DeviceEndpointHooks hooks) {
  std::unique_ptr<DeviceEndpoint> e(new DeviceEndpoint(bus, std::move(role), std::move(hooks)));
  e->status_writer_ = bus.createWriter(BusTopic::stimulator_status);
  e->heartbeat_writer_ = bus.createWriter(BusTopic::heartbeat);
  e->command_reader_ = bus.createReader(BusTopic::stimulation_command, e->command_listener_.get());
  e->control_reader_ = bus.createReader(BusTopic::session_control, e->control_listener_.get());
  if (!e->status_writer_ || !e->heartbeat_writer_ || !e->command_reader_ || !e->control_reader_) {
    return Error{"DDS: cannot create the " + e->role_ + "'s readers and writers"};
  }
  return e;
}

DeviceEndpoint::~DeviceEndpoint() {
  // readers first: their listeners are about to go
  if (command_reader_) bus_.deleteReader(command_reader_);
  if (control_reader_) bus_.deleteReader(control_reader_);
  if (status_writer_) bus_.deleteWriter(status_writer_);
  if (heartbeat_writer_) bus_.deleteWriter(heartbeat_writer_);
}

std::optional<DeviceEndpoint::CommandSlot::Stamped> DeviceEndpoint::newestCommand() const {
  return command_listener_->latest.load();
}

std::vector<msg::SessionControl> DeviceEndpoint::takeControls() {
  return control_listener_->drain();
}

bool DeviceEndpoint::controllerLost() const {
  return command_listener_->seen.load(std::memory_order_acquire) && aliveControllers() == 0;
}

int DeviceEndpoint::aliveControllers() const {
  return command_listener_->alive_writers.load(std::memory_order_acquire);
}

void DeviceEndpoint::publishStatus(const DeviceStatusReport& report) {
  msg::StimulatorStatus status;
  setApplied(status, report.applied);
  status.stop_reason(report.stop_reason);
  status.electrode_fault(report.electrode_fault);
  status.connection_fault(report.connection_fault);
  status.acknowledged_command(report.acknowledged_command);
  status.acknowledged_control(acknowledged_control_);
  status.sequence_number(++status_sequence_);
  status_writer_->write(&status);
}

void DeviceEndpoint::publishHeartbeat() {
  msg::Heartbeat beat;
  beat.sender_role(role_);
  beat.sequence_number(++heartbeat_sequence_);
  heartbeat_writer_->write(&beat);
}

void DeviceEndpoint::publishDue(Clock::time_point now, bool changed,
                                const std::function<DeviceStatusReport()>& report) {
  if (changed || now >= next_status_) {
    publishStatus(report());
    next_status_ = now + kStatusPeriod;
  }
  if (now >= next_heartbeat_) {
    publishHeartbeat();
    next_heartbeat_ = now + kHeartbeatPeriod;
  }
}

}  // namespace fes::devices
