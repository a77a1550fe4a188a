#include "rehastim/rehastim_stimulator.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <utility>

namespace fes::devices {

namespace sm = sciencemode1;
using Clock = std::chrono::steady_clock;

std::string validateRehaStimConfig(const RehaStimConfig& config) {
  if (config.port_path.empty()) return "RehaStim1: port_path is empty";
  std::array<bool, sm::kChannels + 1> used{};
  int wired = 0;
  for (size_t c = 0; c < config.channel_map.size(); ++c) {
    const int ch = config.channel_map[c];
    const std::string field = "RehaStim1: channel_map[" + std::to_string(c) + "]";
    if (ch < 0 || ch > sm::kChannels) {
      return field + " = " + std::to_string(ch) + " is outside [0, 8] (0 = not wired)";
    }
    if (ch == 0) continue;
    if (used[static_cast<size_t>(ch)]) {
      return field + " = " + std::to_string(ch) + ": that RehaStim channel is already mapped";
    }
    used[static_cast<size_t>(ch)] = true;
    ++wired;
  }
  if (wired == 0) return "RehaStim1: channel_map wires no channel";
  auto positive = [](const char* name, std::chrono::milliseconds value) -> std::string {
    if (value.count() > 0 && value.count() <= 10000) return {};
    return std::string("RehaStim1: ") + name + " = " + std::to_string(value.count()) +
           " ms is outside [1, 10000] ms";
  };
  if (auto m = positive("ack_timeout", config.ack_timeout); !m.empty()) return m;
  if (auto m = positive("write_timeout", config.write_timeout); !m.empty()) return m;
  if (auto m = positive("stop_lock_timeout", config.stop_lock_timeout); !m.empty()) return m;
  return positive("stop_write_timeout", config.stop_write_timeout);
}

std::optional<RehaStimPulse> toDevicePulse(const session::ChannelPulse& pulse) {
  const double current = pulse.current_mA;
  const double width = pulse.pulse_width_us;
  if (!std::isfinite(current) || !std::isfinite(width) || current < 0.0 || width < 0.0) {
    return std::nullopt;
  }
  // down to the device's steps: never more than commanded
  const double steps =
      std::floor(std::min(current, kRehaStimMaxCurrent_mA) / kRehaStimCurrentStep_mA);
  RehaStimPulse out;
  out.current_mA = static_cast<int>(steps * kRehaStimCurrentStep_mA);
  out.pulse_width_us = static_cast<int>(std::floor(std::min(width, kRehaStimMaxPulseWidth_us)));
  if (out.pulse_width_us < kRehaStimMinPulseWidth_us || out.current_mA == 0) return RehaStimPulse{};
  return out;
}

Result<std::unique_ptr<RehaStimStimulator>> RehaStimStimulator::open(const RehaStimConfig& config) {
  if (auto m = validateRehaStimConfig(config); !m.empty()) return Error{m};
  auto port = SerialPort::open(config.port_path);
  if (!port) return Error{"RehaStim1: " + port.error()};
  return std::unique_ptr<RehaStimStimulator>(
      new RehaStimStimulator(config, std::move(port).value()));
}

RehaStimStimulator::RehaStimStimulator(const RehaStimConfig& config, SerialPort port)
    : config_(config), port_(std::move(port)) {}

RehaStimStimulator::~RehaStimStimulator() {
  // never leave the device stimulating on the last command
  const std::lock_guard lock(write_mutex_);
  if (channel_list_) (void)port_.write(sm::encodeStop(), config_.stop_write_timeout);
}

std::string RehaStimStimulator::describe() const { return "RehaStim1 on " + config_.port_path; }

std::string RehaStimStimulator::deviceFault() const {
  const std::lock_guard lock(fault_mutex_);
  return fault_;
}

void RehaStimStimulator::clearFault() {
  {
    const std::lock_guard lock(fault_mutex_);
    fault_.clear();
  }
  channel_list_.reset();
}

bool RehaStimStimulator::fail(const std::string& why) {
  channel_list_.reset();  // whatever the device does now, start over with an init
  {
    const std::lock_guard lock(fault_mutex_);
    if (fault_.empty()) fault_ = describe() + ": " + why;
  }
  // and stop it now, not only when the caller gets to it: a device that refused or did
  // not answer may still be applying the previous update
  const std::lock_guard lock(write_mutex_);
  (void)port_.write(sm::encodeStop(), config_.stop_write_timeout);
  writePendingStop();
  return false;
}

void RehaStimStimulator::writePendingStop() {
  if (!stop_pending_.exchange(false, std::memory_order_acq_rel)) return;
  const std::string error = port_.write(sm::encodeStop(), config_.stop_write_timeout);
  if (!error.empty()) {
    const std::lock_guard lock(fault_mutex_);
    if (fault_.empty()) fault_ = describe() + ": stop not sent: " + error;
  }
}

void RehaStimStimulator::stopAll() {
  stop_generation_.fetch_add(1, std::memory_order_acq_rel);
  stop_pending_.store(true, std::memory_order_release);
  // try_lock polled for a bounded time (not timed_mutex::try_lock_for, whose clocklock
  // thread sanitizers do not follow); apply() holds the mutex only while writing a packet
  const auto deadline = Clock::now() + config_.stop_lock_timeout;
  for (;;) {
    if (write_mutex_.try_lock()) {
      writePendingStop();
      write_mutex_.unlock();
      return;
    }
    if (Clock::now() >= deadline) return;  // the holder writes the pending stop itself
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
}

std::string RehaStimStimulator::exchange(const sm::Bytes& packet, sm::CommandKind kind,
                                         unsigned long generation, bool& superseded) {
  {
    const std::lock_guard lock(write_mutex_);
    if (stop_generation_.load(std::memory_order_acquire) != generation) {
      superseded = true;
      writePendingStop();
      return {};
    }
    port_.discardInput();  // stale answers (to a stop, or a late one) are not this one's
    std::string error = port_.write(packet, config_.write_timeout);
    writePendingStop();
    if (!error.empty()) return error;
  }
  const auto deadline = Clock::now() + config_.ack_timeout;
  std::array<uint8_t, 16> buffer{};
  for (;;) {
    // rounded up: never gives up before the configured time
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) {
      return std::string("no acknowledgement of the ") + sm::toString(kind) + " within " +
             std::to_string(config_.ack_timeout.count()) + " ms";
    }
    auto n = port_.read(buffer, left);
    if (!n) return n.error();
    for (size_t i = 0; i < n.value(); ++i) {
      const sm::Acknowledgement ack = sm::decodeAcknowledgement(buffer[i]);
      if (ack.kind != kind) continue;  // e.g. the answer to a stopAll() meanwhile
      if (ack.ok) return {};
      return std::string("error acknowledgement of the ") + sm::toString(kind) + " (byte 0x" +
             "0123456789ABCDEF"[buffer[i] >> 4] + "0123456789ABCDEF"[buffer[i] & 0xF] + ")";
    }
  }
}

bool RehaStimStimulator::apply(const session::StimulationCommand& command) {
  const unsigned long generation = stop_generation_.load(std::memory_order_acquire);
  if (generation != list_generation_) channel_list_.reset();  // stopped since: init again
  if (!deviceFault().empty()) return false;

  // the device's pulse per RehaStim channel, and the channel list of those that pulse
  std::array<RehaStimPulse, sm::kChannels> pulses{};
  uint8_t channel_stim = 0;
  uint8_t wired = 0;
  for (size_t c = 0; c < command.channels.size(); ++c) {
    const int ch = config_.channel_map[c];
    if (ch == 0) continue;  // not wired
    wired = static_cast<uint8_t>(wired | (1u << (ch - 1)));
    const auto pulse = toDevicePulse(command.channels[c]);
    if (!pulse) {
      return fail("command refused: channel " + std::to_string(c) + " current " +
                  std::to_string(command.channels[c].current_mA) + " mA, width " +
                  std::to_string(command.channels[c].pulse_width_us) + " us (need finite, >= 0)");
    }
    if (pulse->current_mA == 0 || pulse->pulse_width_us == 0) continue;
    pulses[static_cast<size_t>(ch - 1)] = *pulse;
    channel_stim = static_cast<uint8_t>(channel_stim | (1u << (ch - 1)));
  }

  bool superseded = false;
  if (channel_stim == 0) {  // nothing pulses: stop (once) instead of an empty list
    if (!channel_list_) return true;
    const std::string error =
        exchange(sm::encodeStop(), sm::CommandKind::stop, generation, superseded);
    channel_list_.reset();
    if (superseded || stop_generation_.load() != generation) return true;
    return error.empty() ? true : fail(error);
  }

  // fixed list: every wired channel stays in it, the silent ones with a 0 us / 0 mA pulse
  if (config_.channel_list == RehaStimChannelList::all_wired) channel_stim = wired;
  const auto main_time = sm::mainTimeForFrequency(command.frequency_Hz);
  if (!main_time) return fail("command refused: " + main_time.error());
  sm::InitFields init;
  init.channel_stim = channel_stim;
  init.group_time = sm::minimumGroupTime(channel_stim);
  init.main_time = main_time.value();
  sm::UpdateFields update;
  for (int ch = 0; ch < sm::kChannels; ++ch) {
    if ((channel_stim & (1u << ch)) == 0) continue;
    const auto& p = pulses[static_cast<size_t>(ch)];
    update.channels.push_back(
        {static_cast<int>(sm::PulseMode::single), p.pulse_width_us, p.current_mA});
  }
  const auto init_bytes = sm::encodeInit(init);
  if (!init_bytes) return fail("command refused: " + init_bytes.error());
  const auto update_bytes = sm::encodeUpdate(update, init);
  if (!update_bytes) return fail("command refused: " + update_bytes.error());

  if (channel_list_ != init) {
    channel_list_.reset();
    const std::string error =
        exchange(init_bytes.value(), sm::CommandKind::init, generation, superseded);
    if (superseded || stop_generation_.load() != generation) return true;  // the stop wins
    if (!error.empty()) return fail(error);
    channel_list_ = init;
    list_generation_ = generation;
  }
  const auto sent = Clock::now();
  const std::string error =
      exchange(update_bytes.value(), sm::CommandKind::update, generation, superseded);
  if (superseded || stop_generation_.load() != generation) {
    channel_list_.reset();
    return true;
  }
  if (!error.empty()) return fail(error);
  last_round_trip_s_ = std::chrono::duration<double>(Clock::now() - sent).count();
  max_round_trip_s_ = std::max(max_round_trip_s_, last_round_trip_s_);
  ++updates_sent_;
  return true;
}

}  // namespace fes::devices
