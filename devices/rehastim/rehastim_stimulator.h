#pragma once
// The Hasomed RehaStim1 on a serial port (ScienceMode1, Continuous Channel List mode) as
// a StimulatorDevice: the safety layer in front of it is what a session sees.
//
// Channels: FES Cycle channel c (session::channelOf(leg, group): 0-2 right quadriceps,
// hamstrings, gluteus; 3-5 left) drives RehaStim channel channel_map[c] (1..8; 0 = not
// wired, never stimulated). The channel list holds the channels that pulse in the
// command (current and width both non-zero after conversion), or with
// RehaStimChannelList::all_wired every wired channel (silent ones get 0 us / 0 mA, so a
// muscle switching on or off needs no new init); when the list or the frequency changes,
// apply() sends an init, then every apply() sends an update, each waited for its
// acknowledgement. A command with no pulsing channel sends a stop. Single pulses only
// (Mode 0), no low-frequency channels.
//
// Conversion to the device's steps, never above the command: current rounded DOWN to the
// 2 mA step (0..126 mA; above 126 -> 126), pulse width DOWN to whole us (above 500 ->
// 500; below the device's 20 us -> no pulse), frequency to the Main_Time whose frequency
// is the nearest not above it (sciencemode1::mainTimeForFrequency). Non-finite or
// negative values, or a frequency the channel list cannot run at, refuse the command.
// Any failure (refused command, error acknowledgement, timeout, port error) sends a stop
// at once and keeps the fault until clearFault().
//
// Threads: apply() (and clearFault()) from one thread at a time, the session's. stopAll()
// from any thread, never waiting on apply(): it bumps a stop generation and tries the
// port's write mutex for a short stop_lock_timeout (apply holds it only while writing one
// packet, never while waiting for an acknowledgement), then writes 0xC0 with a short
// timeout and does not wait for its acknowledgement. If the mutex cannot be had in time
// (a write stuck on CTS), the stop is left pending and the holder writes it before it lets
// go of the mutex. apply() checks the stop generation under the mutex before each packet:
// a stop that came after apply() began wins, nothing more is written, and apply() returns
// true without a fault (the device is stopped, as the later call asked). After a stop the
// next apply() starts again with an init.
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/result.h"
#include "rehastim/sciencemode1_codec.h"
#include "rehastim/serial_port.h"
#include "safety/stimulator_device.h"

namespace fes::devices {

inline constexpr double kRehaStimCurrentStep_mA = 2.0;
inline constexpr double kRehaStimMaxCurrent_mA = 126.0;
inline constexpr double kRehaStimMinPulseWidth_us = 20.0;
inline constexpr double kRehaStimMaxPulseWidth_us = 500.0;

enum class RehaStimChannelList { pulsing, all_wired };

struct RehaStimConfig {
  std::string port_path;  // /dev/ttyUSB0, or a pty slave in the tests
  // RehaStim channel (1..8) per FES Cycle channel, 0 = not wired
  std::array<int, session::kStimulationChannels> channel_map{1, 2, 3, 4, 5, 6};
  // pulsing: the list follows the muscles that are on (an init at every on/off edge);
  // all_wired: one list for the whole session (an init only on a new frequency).
  RehaStimChannelList channel_list = RehaStimChannelList::pulsing;
  // The device answers in about 2 ms; an answer later than this is a lost device.
  std::chrono::milliseconds ack_timeout{50};
  // One packet (at most 25 bytes = 2.4 ms at 115200 8N2) held back longer is a stuck port.
  std::chrono::milliseconds write_timeout{20};
  // stopAll(): waiting for the write mutex, and for the stop byte to leave.
  std::chrono::milliseconds stop_lock_timeout{5};
  std::chrono::milliseconds stop_write_timeout{5};
};
// "" = valid, else one line naming the field, its value and the allowed range.
std::string validateRehaStimConfig(const RehaStimConfig& config);

// The device's pulse for one commanded channel pulse (rules above); nothing when the
// values are non-finite or negative. {0, 0} = no pulse.
struct RehaStimPulse {
  int current_mA = 0;
  int pulse_width_us = 0;
  bool operator==(const RehaStimPulse&) const = default;
};
std::optional<RehaStimPulse> toDevicePulse(const session::ChannelPulse& pulse);

class RehaStimStimulator final : public StimulatorDevice {
 public:
  // Opens and configures the port; fails on a bad config or a port that cannot be set up.
  static Result<std::unique_ptr<RehaStimStimulator>> open(const RehaStimConfig& config);
  ~RehaStimStimulator() override;
  RehaStimStimulator(const RehaStimStimulator&) = delete;
  RehaStimStimulator& operator=(const RehaStimStimulator&) = delete;

  bool apply(const session::StimulationCommand& command) override;
  void stopAll() override;
  // Why the last exchange failed (error acknowledgement, timeout, port error, refused
  // command), kept until clearFault(); "" while none.
  std::string deviceFault() const override;
  std::string describe() const override;  // "RehaStim1 on /dev/ttyUSB0"
  // Clears the fault after the user checked the device (a rig's clearSafetyStop); the
  // next apply() re-initialises the channel list.
  void clearFault();

  // The packets and timing of the last successful apply(), for tests and reports.
  const std::optional<sciencemode1::InitFields>& channelList() const { return channel_list_; }
  // send-to-acknowledgement time of the last update, and the largest since open, s
  double lastUpdateRoundTrip_s() const { return last_round_trip_s_; }
  double maxUpdateRoundTrip_s() const { return max_round_trip_s_; }
  long updatesSent() const { return updates_sent_; }
  const SerialPort& port() const { return port_; }

 private:
  RehaStimStimulator(const RehaStimConfig& config, SerialPort port);
  // Writes one packet and waits for its acknowledgement. "" = acknowledged OK; else the
  // fault. `superseded` set when a stopAll() came since `generation` (nothing written).
  std::string exchange(const sciencemode1::Bytes& packet, sciencemode1::CommandKind kind,
                       unsigned long generation, bool& superseded);
  // under write_mutex_: writes a stop left pending by stopAll()
  void writePendingStop();
  bool fail(const std::string& why);

  RehaStimConfig config_;
  SerialPort port_;
  std::mutex write_mutex_;
  std::atomic<unsigned long> stop_generation_{0};
  std::atomic<bool> stop_pending_{false};
  mutable std::mutex fault_mutex_;
  std::string fault_;
  // session thread only
  std::optional<sciencemode1::InitFields> channel_list_;  // nothing = stopped, init next
  unsigned long list_generation_ = 0;  // stop generation the channel list was sent in
  double last_round_trip_s_ = 0.0;
  double max_round_trip_s_ = 0.0;
  long updates_sent_ = 0;
};

}  // namespace fes::devices
