#pragma once
// A rig on the device bus as a SessionRig: the crank sensor and stimulator are whatever
// bike / stimulator bridge answers on the domain, the session clock is the wall clock, and
// the session is given only the safety layer around the DDS stimulator (with the
// wall-clock controller watchdog). Between sessions, rest and prepare are published as
// rt/fescycle/session_control: the bike simulator honours them at once; on a real rig the
// operator parks the crank (and the rest takes its real time). An emergency stop on the
// bus from anyone (a UI button, an operator) latches the layer.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/result.h"
#include "dds/dds_bus.h"
#include "dds/dds_crank_sensor.h"
#include "dds/dds_stimulator.h"
#include "dds/wall_clock.h"
#include "safety/safety_layer.h"
#include "session/rig_ports.h"

namespace fes::devices {

// What is on the bus, for the UI's discovery status.
struct DdsDiscovery {
  int crank_writers = 0;  // bikes / crank sensors matched
  int crank_writers_alive = 0;
  int stimulators = 0;  // stimulation command readers matched
  int stimulator_status_writers = 0;
  std::string peer_role;               // the newest heartbeat's sender_role ("bike-sim"), or ""
  double heartbeat_age_s = -1.0;       // since the newest heartbeat of the rig's side; -1: none yet
  bool stimulator_responding = false;  // its status arrived within the status deadline
};

class DdsRig final : public session::SessionRig {
 public:
  // Waits up to `discovery_timeout` for a crank writer, a stimulator, its first status and
  // a heartbeat of the rig's side; fails naming what is missing. `limits`: the rider's
  // (limitsFromSettings).
  static Result<std::unique_ptr<DdsRig>> create(const DdsOptions& options,
                                                const SafetyLimits& limits,
                                                std::chrono::milliseconds discovery_timeout);
  // The same rig without waiting: discovery goes on in the background (a UI polls
  // discovery() and discovered() until the rig answers).
  static Result<std::unique_ptr<DdsRig>> open(const DdsOptions& options,
                                              const SafetyLimits& limits);
  ~DdsRig() override;
  DdsRig(const DdsRig&) = delete;
  DdsRig& operator=(const DdsRig&) = delete;

  session::RigPorts ports() override;
  void rest(double seconds) override;
  void prepareSession(double start_crank_deg) override;
  bool clearSafetyStop() override;
  std::string describe() const override;

  // Any thread (what the listeners stored; never blocks on the bus).
  DdsDiscovery discovery() const;
  // create()'s condition: a live crank writer, a stimulator with a fresh status and a
  // heartbeat of the rig's side.
  bool discovered() const;
  // Publishes an emergency stop on the bus and latches the layer (a UI button).
  void emergencyStop();
  SafetyLayer& safety() { return *safety_; }
  DdsStimulator& stimulator() { return *stimulator_; }
  DdsCrankSensor& sensor() { return *sensor_; }
  WallSessionClock& clock() { return clock_; }
  // the wall-clock watchdog that stops the device when the session loop stops sending
  static constexpr std::chrono::milliseconds kControllerWatchdog{100};

 private:
  class ControlListener;
  class HeartbeatListener;
  DdsRig() = default;
  // publishes one control message; the number it carries
  std::uint32_t publishControl(std::uint8_t kind, double start_crank_deg, double rest_s);
  // until the stimulator's status acknowledges control `number`, at most `timeout`
  bool waitAcknowledged(std::uint32_t number, std::chrono::milliseconds timeout) const;
  void heartbeatLoop();
  bool simulatedPeer() const;

  std::unique_ptr<DdsBus> bus_;
  WallSessionClock clock_;
  std::unique_ptr<DdsCrankSensor> sensor_;
  std::unique_ptr<DdsStimulator> stimulator_;
  std::unique_ptr<SafetyLayer> safety_;
  std::unique_ptr<ControlListener> control_listener_;
  std::unique_ptr<HeartbeatListener> heartbeat_listener_;
  eprosima::fastdds::dds::DataWriter* control_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* control_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* heartbeat_writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* heartbeat_reader_ = nullptr;
  std::atomic<std::uint32_t> control_number_{0};
  std::uint32_t session_id_ = 0;
  std::mutex heartbeat_mutex_;
  std::condition_variable heartbeat_wake_;
  bool quit_ = false;
  std::thread heartbeat_thread_;
};

}  // namespace fes::devices
