#include "dds/dds_rig.h"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "dds/dds_qos.h"
#include "dds/latest_sample.h"

namespace fes::devices {
namespace dds = eprosima::fastdds::dds;
namespace {

constexpr std::chrono::milliseconds kAcknowledgeTimeout{2000};
constexpr std::chrono::milliseconds kFirstSampleTimeout{1000};
constexpr std::chrono::milliseconds kPoll{2};
// how long a stale crank stream may take to come back before its stop cannot be cleared:
// longer than the status deadline, so a dead bike also shows as not responding
constexpr std::chrono::milliseconds kStreamBack{400};
constexpr const char* kSimulatedRole = "bike-sim";

}  // namespace

// an emergency stop from anyone on the bus latches the layer; nothing else is acted on
class DdsRig::ControlListener final : public dds::DataReaderListener {
 public:
  explicit ControlListener(DdsRig& rig) : rig_(rig) {}
  void on_data_available(dds::DataReader* reader) override {
    fescycle::msg::SessionControl control;
    dds::SampleInfo info;
    while (reader->take_next_sample(&control, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && control.kind() == fescycle::msg::SESSION_EMERGENCY_STOP &&
          rig_.safety_) {
        rig_.safety_->emergencyStop();  // atomic latch + one non-blocking write
      }
    }
  }

 private:
  DdsRig& rig_;
};

class DdsRig::HeartbeatListener final : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* reader) override {
    fescycle::msg::Heartbeat beat;
    dds::SampleInfo info;
    while (reader->take_next_sample(&beat, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && beat.sender_role() != "controller") {
        latest.store(beat, LatestSample<int>::Clock::now());
      }
    }
  }
  LatestSample<fescycle::msg::Heartbeat> latest;
};

Result<std::unique_ptr<DdsRig>> DdsRig::create(const DdsOptions& options,
                                               const SafetyLimits& limits,
                                               std::chrono::milliseconds discovery_timeout) {
  auto opened = open(options, limits);
  if (!opened) return Error{opened.error()};
  std::unique_ptr<DdsRig> rig = std::move(opened).value();
  // discovery: a bike (crank writer), a stimulator (command reader) and its first status
  const auto deadline = std::chrono::steady_clock::now() + discovery_timeout;
  while (!rig->discovered()) {
    if (std::chrono::steady_clock::now() > deadline) {
      const DdsDiscovery d = rig->discovery();
      return Error{"DDS: no rig answered on domain " + std::to_string(options.domain) + " within " +
                   std::to_string(discovery_timeout.count()) + " ms (crank writers " +
                   std::to_string(d.crank_writers_alive) + ", stimulators " +
                   std::to_string(d.stimulators) + ", status " +
                   (rig->stimulator_->latestStatus() ? "stale" : "none") + ", heartbeat " +
                   (d.peer_role.empty() ? "none" : d.peer_role) + ")"};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds{10});
  }
  return rig;
}

Result<std::unique_ptr<DdsRig>> DdsRig::open(const DdsOptions& options,
                                             const SafetyLimits& limits) {
  std::unique_ptr<DdsRig> rig(new DdsRig());
  auto bus = DdsBus::create(options);
  if (!bus) return Error{bus.error()};
  rig->bus_ = std::move(bus).value();
  auto sensor = DdsCrankSensor::create(*rig->bus_, rig->clock_);
  if (!sensor) return Error{sensor.error()};
  rig->sensor_ = std::move(sensor).value();
  auto stimulator = DdsStimulator::create(*rig->bus_);
  if (!stimulator) return Error{stimulator.error()};
  rig->stimulator_ = std::move(stimulator).value();
  auto safety = SafetyLayer::create(*rig->stimulator_, *rig->sensor_, rig->clock_, limits);
  if (!safety) return Error{safety.error()};
  rig->safety_ = std::move(safety).value();
  if (auto started = rig->safety_->startWatchdog(kControllerWatchdog); !started) {
    return Error{started.error()};
  }
  rig->control_listener_ = std::make_unique<ControlListener>(*rig);
  rig->heartbeat_listener_ = std::make_unique<HeartbeatListener>();
  rig->control_writer_ = rig->bus_->createWriter(BusTopic::session_control);
  rig->control_reader_ =
      rig->bus_->createReader(BusTopic::session_control, rig->control_listener_.get());
  rig->heartbeat_writer_ = rig->bus_->createWriter(BusTopic::heartbeat);
  rig->heartbeat_reader_ =
      rig->bus_->createReader(BusTopic::heartbeat, rig->heartbeat_listener_.get());
  if (!rig->control_writer_ || !rig->control_reader_ || !rig->heartbeat_writer_ ||
      !rig->heartbeat_reader_) {
    return Error{"DDS: cannot create the session control / heartbeat endpoints"};
  }
  rig->heartbeat_thread_ = std::thread([r = rig.get()] { r->heartbeatLoop(); });
  return rig;
}

DdsRig::~DdsRig() {
  if (safety_) safety_->stopAll();
  {
    std::lock_guard lock(heartbeat_mutex_);
    quit_ = true;
  }
  heartbeat_wake_.notify_all();
  if (heartbeat_thread_.joinable()) heartbeat_thread_.join();
  if (bus_) {
    bus_->deleteReader(control_reader_);
    bus_->deleteReader(heartbeat_reader_);
    bus_->deleteWriter(control_writer_);
    bus_->deleteWriter(heartbeat_writer_);
  }
  // the layer (and its watchdog thread) before the device it stops, the device before the bus
  safety_.reset();
  stimulator_.reset();
  sensor_.reset();
  bus_.reset();
}

void DdsRig::heartbeatLoop() {
  fescycle::msg::Heartbeat beat;
  beat.sender_role("controller");
  std::unique_lock lock(heartbeat_mutex_);
  while (!quit_) {
    beat.sequence_number(beat.sequence_number() + 1);
    heartbeat_writer_->write(&beat);
    heartbeat_wake_.wait_for(lock, kHeartbeatPeriod, [this] { return quit_; });
  }
}

session::RigPorts DdsRig::ports() { return {sensor_.get(), safety_.get(), &clock_, nullptr}; }

std::uint32_t DdsRig::publishControl(std::uint8_t kind, double start_crank_deg, double rest_s) {
  fescycle::msg::SessionControl control;
  control.kind(kind);
  control.start_crank_deg(start_crank_deg);
  control.rest_s(rest_s);
  control.session_id(session_id_);
  const std::uint32_t number = control_number_.fetch_add(1, std::memory_order_relaxed) + 1;
  control.control_number(number);
  control_writer_->write(&control);
  return number;
}

bool DdsRig::waitAcknowledged(std::uint32_t number, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (const auto status = stimulator_->latestStatus();
        status && status->acknowledged_control() >= number) {
      return true;
    }
    std::this_thread::sleep_for(kPoll);
  }
  return false;
}

bool DdsRig::simulatedPeer() const {
  const auto beat = heartbeat_listener_->latest.load();
  return beat && beat->sample.sender_role() == kSimulatedRole;
}

void DdsRig::rest(double seconds) {
  safety_->stopAll();
  const std::uint32_t n = publishControl(fescycle::msg::SESSION_REST, 0.0, seconds);
  waitAcknowledged(n, kAcknowledgeTimeout);
  // the simulated rider recovers at once; a person needs the real time
  if (!simulatedPeer() && seconds > 0.0) {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  }
}

void DdsRig::prepareSession(double start_crank_deg) {
  safety_->stopAll();
  ++session_id_;
  // the rig's time_s restarts between the prepare's publication and its acknowledgement:
  // the sensor judges the samples' age by it from now on
  const auto sent = std::chrono::steady_clock::now();
  if (waitAcknowledged(publishControl(fescycle::msg::SESSION_PREPARE, start_crank_deg, 0.0),
                       kAcknowledgeTimeout)) {
    sensor_->beginSession(sent, std::chrono::steady_clock::now());
  } else {
    sensor_->endSession();
  }
  // a latched stop holds (an e-stop pressed during the rest); only clearSafetyStop clears
  if (!safety_->latched()) {
    waitAcknowledged(publishControl(fescycle::msg::SESSION_START, 0.0, 0.0), kAcknowledgeTimeout);
  }
  // the session clock restarts; the first fresh sample of the parked crank before time 0 ends
  const auto deadline = std::chrono::steady_clock::now() + kFirstSampleTimeout;
  clock_.restart();
  while (!sensor_->latest() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(kPoll);
  }
  clock_.restart();
  if (!safety_->latched()) safety_->reset();
}

bool DdsRig::clearSafetyStop() {
  using session::StopCause;
  // a pressed emergency stop is the user's to clear, a lost device stays lost, and a
  // device that still reports a fault of its own (electrode, not responding) stays stopped
  const StopCause fault = safety_->fault();
  if (fault == StopCause::emergency_stop || fault == StopCause::lost_device) return false;
  // stale crank data clears only when the stream is back: fresh samples and a responding
  // stimulator within kStreamBack (a starved moment on a loaded machine), not a frozen,
  // late or dead bike, which would stop every later session at its start
  if (fault == StopCause::stale_crank_data) {
    const auto back = [this] {
      const auto reading = sensor_->latest();
      const double fresh_s = std::chrono::duration<double>(kCrankDeadline).count();
      return reading && clock_.now_s() - reading->time_s <= fresh_s &&
             stimulator_->deviceFault() != "stimulator not responding";
    };
    const auto deadline = std::chrono::steady_clock::now() + kStreamBack;
    while (!back()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(kPoll);
    }
  }
  if (fault == StopCause::device_fault) {
    const std::string device = stimulator_->deviceFault();
    if (device == "emergency stop" || device == "stimulator not responding" ||
        device == "electrode fault" || device == "stimulator connection fault") {
      return false;
    }
  }
  safety_->reset();
  return true;
}

DdsDiscovery DdsRig::discovery() const {
  DdsDiscovery d;
  const DdsCrankSensor::Stats s = sensor_->stats();
  d.crank_writers = s.matched_writers;
  d.crank_writers_alive = s.alive_writers;
  d.stimulators = stimulator_->matchedCommandReaders();
  d.stimulator_status_writers = stimulator_->matchedStatusWriters();
  if (const auto beat = heartbeat_listener_->latest.load()) {
    d.peer_role = beat->sample.sender_role();
    d.heartbeat_age_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - beat->arrived).count();
  }
  d.stimulator_responding = stimulator_->latestStatus().has_value() &&
                            stimulator_->deviceFault() != "stimulator not responding";
  return d;
}

bool DdsRig::discovered() const {
  // the peer's heartbeat too: its role decides whether a rest takes real time
  const DdsDiscovery d = discovery();
  return d.crank_writers_alive > 0 && d.stimulators > 0 && !d.peer_role.empty() &&
         d.stimulator_responding;
}

std::string DdsRig::describe() const {
  const DdsDiscovery d = discovery();
  return "DDS rig on domain " + std::to_string(bus_->domain()) + " (" +
         (d.peer_role.empty() ? std::string("unknown peer") : d.peer_role) + ", " +
         std::to_string(d.crank_writers) + " crank sensor(s), " + std::to_string(d.stimulators) +
         " stimulator(s))";
}

void DdsRig::emergencyStop() {
  safety_->emergencyStop();
  publishControl(fescycle::msg::SESSION_EMERGENCY_STOP, 0.0, 0.0);
}

}  // namespace fes::devices
