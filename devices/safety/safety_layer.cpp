#include "safety/safety_layer.h"

#include <algorithm>
#include <cmath>

namespace fes::devices {
using session::StopCause;

namespace {

constexpr double kTimeEps_s = 1e-9;

// a finite, positive value or 0 (NaN, +-inf and negatives carry no meaning for a pulse)
double positiveOrZero(double v) { return std::isfinite(v) && v > 0.0 ? v : 0.0; }

bool stimulates(const session::StimulationCommand& command) {
  return std::any_of(
      command.channels.begin(), command.channels.end(),
      [](const session::ChannelPulse& p) { return p.current_mA > 0.0 && p.pulse_width_us > 0.0; });
}

}  // namespace

Result<std::unique_ptr<SafetyLayer>> SafetyLayer::create(StimulatorDevice& device,
                                                         session::CrankSensor& sensor,
                                                         const session::SessionClock& clock,
                                                         const SafetyLimits& limits) {
  if (const std::string problem = validateSafetyLimits(limits); !problem.empty()) {
    return Error{problem};
  }
  return std::unique_ptr<SafetyLayer>(new SafetyLayer(device, sensor, clock, limits));
}

SafetyLayer::SafetyLayer(StimulatorDevice& device, session::CrankSensor& sensor,
                         const session::SessionClock& clock, const SafetyLimits& limits)
    : device_(device), sensor_(sensor), clock_(clock), limits_(limits) {
  last_sent_.frequency_Hz = limits_.min_frequency_Hz;
  armed_s_ = last_forward_s_ = clock_.now_s();
}

SafetyLayer::~SafetyLayer() = default;

Result<bool> SafetyLayer::startWatchdog(std::chrono::milliseconds timeout) {
  if (timeout.count() <= 0) {
    return Error{"safety layer: watchdog timeout = " + std::to_string(timeout.count()) +
                 " ms must be positive"};
  }
  lapse_watchdog_.reset();  // joins the old one first
  lapse_watchdog_ = std::make_unique<CommandLapseWatchdog>(
      device_, timeout,
      [this](const std::string& reason) { latch(StopCause::controller_lapse, reason); });
  return true;
}

std::string SafetyLayer::stopReason() const {
  const StopCause f = fault();
  if (f == StopCause::none) return {};
  const std::lock_guard lock(detail_mutex_);
  return fault_detail_.empty() ? toString(f) : toString(f) + std::string(": ") + fault_detail_;
}

void SafetyLayer::controllerAlive(bool stimulating) {
  if (lapse_watchdog_) lapse_watchdog_->commandArrived(stimulating);
}

bool SafetyLayer::deviceFaulted() {
  const std::string text = device_.deviceFault();
  if (text.empty()) return false;
  if (text == kDeviceEmergencyStop) {
    latch(StopCause::emergency_stop, "reported by the stimulator");
  } else {
    latch(StopCause::device_fault, text);
  }
  last_sent_.channels = {};
  return true;
}

void SafetyLayer::stopDevice() {
  device_.stopAll();
  last_sent_.channels = {};
}

void SafetyLayer::latch(StopCause reason, const std::string& detail) {
  bool first = false;
  {
    // the fault is published BEFORE the stop: a send() forwarding meanwhile either lands
    // before this stop (and is stopped by it) or sees the latch after forwarding and stops
    const std::lock_guard lock(detail_mutex_);
    StopCause expected = StopCause::none;
    if (fault_.compare_exchange_strong(expected, reason, std::memory_order_acq_rel)) {
      fault_detail_ = detail;
      first = true;
    }
  }
  device_.stopAll();
  if (first) {
    latched_at_ns_.store(std::chrono::steady_clock::now().time_since_epoch().count(),
                         std::memory_order_release);
  }
}

std::optional<std::chrono::steady_clock::time_point> SafetyLayer::latchedAt() const {
  const auto ns = latched_at_ns_.load(std::memory_order_acquire);
  if (ns == 0 || !latched()) return std::nullopt;
  return std::chrono::steady_clock::time_point(std::chrono::steady_clock::duration(ns));
}

void SafetyLayer::emergencyStop(const std::string& cause) {
  device_.stopAll();  // at once, before even the latch's short lock
  latch(StopCause::emergency_stop, cause);
}

void SafetyLayer::stopAll() {
  stopped_.store(true, std::memory_order_release);
  device_.stopAll();
  controllerAlive(false);
}

void SafetyLayer::reset() {
  {
    const std::lock_guard lock(detail_mutex_);
    fault_.store(StopCause::none, std::memory_order_release);
    fault_detail_.clear();
    latched_at_ns_.store(0, std::memory_order_release);
  }
  if (lapse_watchdog_) lapse_watchdog_->rearm();
  stopped_.store(false, std::memory_order_release);
  last_sent_.channels = {};
  armed_s_ = last_forward_s_ = clock_.now_s();
  stall_since_s_.reset();
}

StopCause SafetyLayer::watchdog(double now, bool stimulating) {
  const std::optional<session::CrankReading> reading = sensor_.latest();
  // no reading yet: its age counts from when the layer was armed
  const double age = reading ? now - reading->time_s : now - armed_s_;
  // a reading from the future or with non-finite values is not from this session's crank
  const bool usable =
      !reading || (reading->time_s <= now + kTimeEps_s && std::isfinite(reading->cadence_rpm) &&
                   std::isfinite(reading->crank_angle_deg));
  if (!usable || !(age <= limits_.stale_sensor_timeout_s + kTimeEps_s)) {
    return StopCause::stale_crank_data;
  }
  const double cadence_rpm = reading ? std::abs(reading->cadence_rpm) : 0.0;
  if (stimulating && cadence_rpm < limits_.stall_cadence_rpm) {
    if (!stall_since_s_ || *stall_since_s_ > now) stall_since_s_ = now;
    if (now - *stall_since_s_ > limits_.stall_time_s) return StopCause::crank_stall;
  } else {
    stall_since_s_.reset();
  }
  return StopCause::none;
}

session::StimulationCommand SafetyLayer::clamp(const session::StimulationCommand& command,
                                               double now) const {
  session::StimulationCommand out;
  const double f = command.frequency_Hz;
  const bool frequency_ok = std::isfinite(f) && f > 0.0;
  out.frequency_Hz = frequency_ok
                         ? std::clamp(f, limits_.min_frequency_Hz, limits_.max_frequency_Hz)
                         : limits_.min_frequency_Hz;
  if (!frequency_ok) return out;  // malformed: no pulses at all
  // a clock that went backwards (a new session without reset) allows no rise
  const double rise_mA = limits_.max_current_rise_mA_per_s * std::max(0.0, now - last_forward_s_);
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    const session::ChannelPulse& in = command.channels[c];
    double current = std::min(positiveOrZero(in.current_mA), limits_.max_current_mA[c]);
    current = std::min(current, last_sent_.channels[c].current_mA + rise_mA);
    const double width = std::min(positiveOrZero(in.pulse_width_us), limits_.max_pulse_width_us);
    // the charge limit keeps the width and lowers the current (the width sets the
    // muscles' recruitment time course the controller chose)
    if (width > 0.0) current = std::min(current, limits_.max_charge_per_pulse_uC * 1000.0 / width);
    if (current > 0.0 && width > 0.0) out.channels[c] = {current, width};
  }
  return out;
}

bool SafetyLayer::send(const session::StimulationCommand& command) {
  if (latched() || deviceFaulted()) {
    stopDevice();
    controllerAlive(false);
    return false;
  }
  const double now = clock_.now_s();
  if (stopped_.exchange(false, std::memory_order_acq_rel)) {
    last_sent_.channels = {};  // after a stop, ramp up from zero again
    last_forward_s_ = now;
  }
  const session::StimulationCommand safe = clamp(command, now);
  if (const StopCause f = watchdog(now, stimulates(safe)); f != StopCause::none) {
    latch(f);
    last_sent_.channels = {};
    controllerAlive(false);
    return false;
  }
  if (latched()) {  // an emergency stop from another thread meanwhile
    last_sent_.channels = {};
    controllerAlive(false);
    return false;
  }
  if (!device_.apply(safe)) {
    latch(StopCause::lost_device);
    last_sent_.channels = {};
    controllerAlive(false);
    return false;
  }
  // an emergency stop (or the watchdog) from another thread may have come while the
  // command was being forwarded (they do not wait for us): stop again so that the device
  // never stays on
  if (latched()) {
    stopDevice();
    return false;
  }
  last_sent_ = safe;
  last_forward_s_ = now;
  controllerAlive(stimulates(safe));
  return true;
}

bool SafetyLayer::check() {
  if (latched() || deviceFaulted()) {
    stopDevice();
    return false;
  }
  const StopCause f = watchdog(clock_.now_s(), stimulates(last_sent_));
  if (f == StopCause::none) {
    // a controller that checks is alive: the device goes on applying last_sent_
    controllerAlive(stimulates(last_sent_));
    return true;
  }
  latch(f);
  last_sent_.channels = {};
  controllerAlive(false);
  return false;
}

}  // namespace fes::devices
