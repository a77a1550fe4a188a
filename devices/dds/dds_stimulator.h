#pragma once
// The controller's stimulator on the bus: apply() and stopAll() publish
// rt/fescycle/stimulation_command; the device's faults come from rt/fescycle/stimulator_status
// (its stop reason, electrode and connection faults, and "stimulator not responding" when
// no status arrived within the status deadline). A raw device: only the safety layer may
// hold it (devices/safety/stimulator_device.h).
//
// Threads: apply() on the session thread; stopAll(), deviceFault() and the rest on any
// thread; the listeners only store.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/result.h"
#include "dds/dds_bus.h"
#include "device_bus.h"
#include "safety/stimulator_device.h"

namespace fes::devices {

class DdsStimulator final : public StimulatorDevice {
 public:
  static Result<std::unique_ptr<DdsStimulator>> create(DdsBus& bus);
  ~DdsStimulator() override;
  DdsStimulator(const DdsStimulator&) = delete;
  DdsStimulator& operator=(const DdsStimulator&) = delete;

  // Publishes the command; false when no stimulator is listening (none matched).
  bool apply(const session::StimulationCommand& command) override;
  // Publishes an all-zero command (never blocks for more than the writer's 5 ms).
  void stopAll() override;
  std::string deviceFault() const override;
  std::string describe() const override;

  // The newest status and how old it is; nothing before the first.
  std::optional<fescycle::msg::StimulatorStatus> latestStatus() const;
  std::optional<std::chrono::steady_clock::duration> statusAge() const;
  int matchedCommandReaders() const;
  int matchedStatusWriters() const;
  std::uint64_t commandsSent() const { return sequence_.load(std::memory_order_relaxed); }

 private:
  class StatusListener;
  class CommandListener;
  explicit DdsStimulator(DdsBus& bus);
  bool publish(const session::StimulationCommand& command);

  DdsBus& bus_;
  std::unique_ptr<StatusListener> status_listener_;
  std::unique_ptr<CommandListener> command_listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* status_reader_ = nullptr;
  std::atomic<std::uint64_t> sequence_{0};
};

}  // namespace fes::devices
