#include "rehastim/stim_bridge_core.h"

#include <cmath>
#include <utility>

#include "rehastim/rehastim_stimulator.h"
#include "safety/real_time_thread.h"

namespace fes::devices {

namespace {

using Clock = std::chrono::steady_clock;

bool stimulates(const session::StimulationCommand& command) {
  for (const auto& c : command.channels) {
    if (c.current_mA > 0.0 && c.pulse_width_us > 0.0) return true;
  }
  return false;
}

std::string number(double value) { return std::to_string(value); }

}  // namespace

std::string validateStimBridgeConfig(const StimBridgeConfig& config) {
  using std::chrono::milliseconds;
  if (config.update_period < milliseconds(1) || config.update_period > milliseconds(1000)) {
    return "stim bridge: update_period = " + std::to_string(config.update_period.count()) +
           " ms is outside [1, 1000] ms";
  }
  if (config.lapse_timeout <= config.update_period || config.lapse_timeout > milliseconds(5000)) {
    return "stim bridge: lapse_timeout = " + std::to_string(config.lapse_timeout.count()) +
           " ms is outside (update_period, 5000] ms";
  }
  if (!(config.max_current_mA > 0.0 && config.max_current_mA <= kRehaStimMaxCurrent_mA)) {
    return "stim bridge: max_current_mA = " + number(config.max_current_mA) +
           " is outside (0, 126] mA (the RehaStim1 delivers at most 126 mA)";
  }
  if (!(config.max_pulse_width_us > 0.0 && config.max_pulse_width_us <= 500.0)) {
    return "stim bridge: max_pulse_width_us = " + number(config.max_pulse_width_us) +
           " is outside (0, 500] us";
  }
  if (!(config.min_frequency_Hz >= 1.0 && config.min_frequency_Hz <= config.max_frequency_Hz &&
        config.max_frequency_Hz <= 100.0)) {
    return "stim bridge: frequency range [" + number(config.min_frequency_Hz) + ", " +
           number(config.max_frequency_Hz) + "] Hz is not inside [1, 100] Hz";
  }
  return {};
}

Result<std::unique_ptr<StimBridgeCore>> StimBridgeCore::create(
    StimulatorDevice& device, const StimBridgeConfig& config,
    std::function<void()> clear_device_fault) {
  if (auto m = validateStimBridgeConfig(config); !m.empty()) return Error{m};
  return std::unique_ptr<StimBridgeCore>(
      new StimBridgeCore(device, config, std::move(clear_device_fault)));
}

StimBridgeCore::StimBridgeCore(StimulatorDevice& device, const StimBridgeConfig& config,
                               std::function<void()> clear_device_fault)
    : device_(device), config_(config), clear_device_fault_(std::move(clear_device_fault)) {
  watchdog_ = std::make_unique<CommandLapseWatchdog>(
      device_, config_.lapse_timeout,
      [this](const std::string& reason) { stopBy("controller lapse: " + reason); });
  sender_ = std::thread([this] { run(); });
}

StimBridgeCore::~StimBridgeCore() {
  {
    const std::lock_guard lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  sender_.join();
  watchdog_.reset();  // joins its thread, the only other caller of stopBy
  device_.stopAll();
}

std::string StimBridgeCore::refusal(const session::StimulationCommand& command) const {
  for (size_t i = 0; i < command.channels.size(); ++i) {
    const auto& c = command.channels[i];
    const std::string channel = "channel " + std::to_string(i);
    if (!std::isfinite(c.current_mA) || c.current_mA < 0.0 ||
        c.current_mA > config_.max_current_mA) {
      return channel + " current = " + number(c.current_mA) + " mA is outside [0, " +
             number(config_.max_current_mA) + "] mA";
    }
    if (!std::isfinite(c.pulse_width_us) || c.pulse_width_us < 0.0 ||
        c.pulse_width_us > config_.max_pulse_width_us) {
      return channel + " pulse width = " + number(c.pulse_width_us) + " us is outside [0, " +
             number(config_.max_pulse_width_us) + "] us";
    }
  }
  // a command without pulses is an "off" whatever its frequency says
  if (stimulates(command) && !(command.frequency_Hz >= config_.min_frequency_Hz &&
                               command.frequency_Hz <= config_.max_frequency_Hz)) {
    return "frequency = " + number(command.frequency_Hz) + " Hz is outside [" +
           number(config_.min_frequency_Hz) + ", " + number(config_.max_frequency_Hz) + "] Hz";
  }
  return {};
}

void StimBridgeCore::onCommand(const session::StimulationCommand& command) {
  const std::string refused = refusal(command);
  {
    const std::lock_guard lock(mutex_);
    ++status_.commands_received;
    if (!status_.stop_reason.empty()) {
      ++status_.commands_dropped;
      return;
    }
    if (refused.empty()) {
      pending_ = command;
      pending_arrived_ = Clock::now();
    }
  }
  if (!refused.empty()) {
    stopBy("command refused: " + refused);
    return;
  }
  watchdog_->commandArrived(stimulates(command));
  wake_.notify_all();
}

void StimBridgeCore::stopBy(const std::string& reason) {
  {
    const std::lock_guard lock(mutex_);
    if (status_.stop_reason.empty()) status_.stop_reason = reason;
    pending_.reset();
    stimulating_ = false;
    status_.applied = {};
    ++stops_;
  }
  wake_.notify_all();
  device_.stopAll();
}

void StimBridgeCore::rearm() {
  {
    const std::lock_guard lock(mutex_);
    status_.stop_reason.clear();
    pending_.reset();
    stimulating_ = false;
    clear_fault_pending_ = static_cast<bool>(clear_device_fault_);
  }
  wake_.notify_all();
  watchdog_->rearm();
}

StimBridgeStatus StimBridgeCore::status() const {
  StimBridgeStatus out;
  {
    const std::lock_guard lock(mutex_);
    out = status_;
    out.stimulating = stimulating_;
  }
  out.last_lapse_latency = watchdog_->lastTripLatency();
  return out;
}

void StimBridgeCore::run() {
  // the lapse rule and the update period hold only if this thread gets a core on time
  (void)makeThreadRealTime(kSessionLoopPriority);
  std::unique_lock lock(mutex_);
  Clock::time_point last_apply = Clock::now();
  const auto woken = [this] { return quit_ || pending_.has_value() || clear_fault_pending_; };
  while (!quit_) {
    session::StimulationCommand command;
    if (clear_fault_pending_) {  // before any apply after rearm(): on the apply() thread
      clear_fault_pending_ = false;
      lock.unlock();
      clear_device_fault_();
      lock.lock();
      continue;
    }
    if (pending_) {  // a new command: forward at once
      command = *pending_;
      pending_.reset();
      current_ = command;
      current_arrived_ = pending_arrived_;
      stimulating_ = stimulates(command);
    } else if (stimulating_) {  // keep the device's update stream going
      const Clock::time_point next = last_apply + config_.update_period;
      if (wake_.wait_until(lock, next, woken)) continue;
      if (!stimulating_ || Clock::now() - current_arrived_ > config_.lapse_timeout) {
        // never repeat a command older than the lapse timeout: the watchdog stops it
        wake_.wait(lock, woken);
        continue;
      }
      command = current_;
    } else {
      wake_.wait(lock, woken);
      continue;
    }
    const long stops_before = stops_;
    lock.unlock();
    const bool applied = device_.apply(command);
    lock.lock();
    ++status_.applies;
    last_apply = Clock::now();
    if (stops_ != stops_before) {
      // a stop came while this apply was under way: it may have landed after the stop
      lock.unlock();
      device_.stopAll();
      lock.lock();
    } else if (applied) {
      status_.applied = command;
    } else {
      const std::string fault = device_.deviceFault();
      lock.unlock();
      stopBy("device fault: " + (fault.empty() ? std::string("command refused") : fault));
      lock.lock();
    }
  }
}

}  // namespace fes::devices
