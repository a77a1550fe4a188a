#pragma once
// The configured limits the safety layer enforces on every command, and the watchdog
// rules that stop stimulation (stale crank data, a stalled crank). Each default's reason
// is given beside it.
#include <array>
#include <string>

#include "core/result.h"
#include "session/rig_ports.h"

namespace fes::devices {

// What the supported stimulators can do at most (Hasomed RehaStim1: 0-126 mA in 2 mA
// steps, 0-500 us pulses; ScienceMode1 encodes 0-127, but the device delivers at most
// 126); configured limits must lie inside.
inline constexpr double kDeviceMaxCurrent_mA = 126.0;
inline constexpr double kDeviceMaxPulseWidth_us = 500.0;
inline constexpr double kDeviceMaxFrequency_Hz = 100.0;
// charge per pulse, uC = mA x us / 1000: 126 mA x 500 us
inline constexpr double kDeviceMaxChargePerPulse_uC = 63.0;

// The defaults are the device's range: a rig is never built with them, but with the
// limits of the rider's configured settings (limitsFromSettings), which may only be lower.
struct SafetyLimits {
  // per channel (session::channelOf(leg, group)), mA
  std::array<double, session::kStimulationChannels> max_current_mA{126, 126, 126, 126, 126, 126};
  double max_pulse_width_us = 500.0;
  // Charge per pulse (current x width / 1000) on any channel: what recruits and what
  // heats the skin under the electrode. A command above it keeps its width and gets its
  // current scaled down so that current x width equals the limit.
  double max_charge_per_pulse_uC = kDeviceMaxChargePerPulse_uC;
  double min_frequency_Hz = 10.0;  // below ~10 Hz FES gives twitches, not a contraction
  double max_frequency_Hz = 50.0;  // above ~50 Hz fatigue grows with no gain in force
  // Ramp: a channel's current may rise by at most this much per second of session time
  // since the previous forwarded command (falls are never delayed). 2000 mA/s lets a
  // 100 mA channel switch fully on within two 25 ms updates (50 mA, then 100 mA): well
  // under the muscles' own 100 ms activation time, while a garbage jump from 0 to the
  // maximum is spread over 50-64 ms.
  double max_current_rise_mA_per_s = 2000.0;
  // No crank reading newer than this (session clock) and stimulation stops: a controller
  // that cannot see the crank cannot know what it is stimulating.
  double stale_sensor_timeout_s = 0.100;
  // Stimulating with |cadence| below stall_cadence_rpm for longer than stall_time_s
  // stops: the crank is jammed or the rider cannot move it. A start from a standstill
  // passes 2 RPM within about 0.5 s, so 4 s never trips on a normal start.
  double stall_cadence_rpm = 2.0;
  double stall_time_s = 4.0;
};

// Every field against its allowed range; empty string = valid, else one line naming
// `source`, the field, the value and the range.
std::string validateSafetyLimits(const SafetyLimits& limits,
                                 const std::string& source = "safety limits");

// The limits of a rider's configured stimulation: per channel the configured maximum
// current, the configured pulse width, the frequency window [min(10 Hz, f), f] around the
// configured frequency f, the charge per pulse the largest configured current x width;
// the watchdog rules at their defaults. Fails (naming `source`, the field and the device's
// range) when the settings lie outside what the device can do.
Result<SafetyLimits> limitsFromSettings(const session::StimulationSettings& settings,
                                        const std::string& source);

// Empty when every configured value lies inside `limits` (what a rig may be built with);
// else one line naming `source`, the field, the value and the limit.
std::string checkSettingsWithinLimits(const session::StimulationSettings& settings,
                                      const SafetyLimits& limits, const std::string& source);

}  // namespace fes::devices
