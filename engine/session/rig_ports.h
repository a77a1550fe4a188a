#pragma once
// The ports a session talks to: a crank sensor, a stimulator, the session's clock and,
// where the rig has one, an assisting push. Real devices (Fast DDS, RehaStim1) and the
// virtual cyclist implement them in devices/; the engine only sees these interfaces.
// Every Stimulator a session is given must be the safety layer (devices/safety), which
// wraps the real device: the engine never holds a raw stimulator.
#include <array>
#include <optional>
#include <string>

#include "pattern/pattern.h"
#include "session/stop_cause.h"

namespace fes::session {

// One crank-encoder sample as the sensor reports it.
struct CrankReading {
  double time_s = 0.0;           // when it was measured, on the session clock
  double crank_angle_deg = 0.0;  // right crank, [0, 360)
  double cadence_rpm = 0.0;      // forward positive
};

class CrankSensor {
 public:
  virtual ~CrankSensor() = default;
  // The newest reading, or nothing when none has arrived yet or the link is lost.
  virtual std::optional<CrankReading> latest() = 0;
};

// One stimulation channel per muscle group and leg.
inline constexpr int kStimulationChannels = 2 * kMuscleGroupCount;
constexpr int channelOf(int leg, MuscleGroup group) {  // leg 0 = right, 1 = left
  return leg * kMuscleGroupCount + static_cast<int>(group);
}

struct ChannelPulse {
  double current_mA = 0.0;
  double pulse_width_us = 0.0;
  bool operator==(const ChannelPulse&) const = default;
};

struct StimulationCommand {
  std::array<ChannelPulse, kStimulationChannels> channels{};
  double frequency_Hz = 40.0;
  bool operator==(const StimulationCommand&) const = default;
};

class Stimulator {
 public:
  virtual ~Stimulator() = default;
  // Applies these pulses from now on; false when the device refused it or is lost (the
  // caller must then stop).
  virtual bool send(const StimulationCommand& command) = 0;
  // All channels to zero at once; the emergency path, must not wait on anything.
  virtual void stopAll() = 0;
  // The command the device is applying now, after any clamping or ramping by a layer in
  // between (what a recording must store); nothing when the implementation cannot say.
  virtual std::optional<StimulationCommand> lastApplied() const { return std::nullopt; }
  // Why the stimulator stopped accepting commands (safety latch, lost device), for people;
  // empty while it accepts them.
  virtual std::string stopReason() const { return {}; }
  // The same stop as a type, what the method decides on (none while it accepts commands).
  // Every stimulator must say: a text is no contract.
  virtual StopCause stopCause() const = 0;
};

// The session's time base. Hardware: the wall clock, and waiting sleeps. Virtual
// cyclist: waiting is simulating the rider up to that time, as fast as the CPU allows.
class SessionClock {
 public:
  virtual ~SessionClock() = default;
  virtual double now_s() const = 0;
  virtual void waitUntil(double time_s) = 0;
};

// An assisting push on the crank (a motor, or a helper's hand), forward positive.
class CrankAssist {
 public:
  virtual ~CrankAssist() = default;
  virtual void setAssistTorque(double torque_Nm) = 0;
};

// Everything a session needs from the rig; `assist` may be null (no motor).
struct RigPorts {
  CrankSensor* sensor = nullptr;
  Stimulator* stimulator = nullptr;  // the safety layer around the device
  SessionClock* clock = nullptr;
  CrankAssist* assist = nullptr;
};

// A rig a method can run sessions on: the ports, plus what happens between sessions.
// Real rig: the user parks the crank and rests. Virtual cyclist: the crank is put at
// rest at the angle and the rider's fatigue recovers over the rest.
class SessionRig {
 public:
  virtual ~SessionRig() = default;
  virtual RigPorts ports() = 0;
  // Rest with no stimulation (fatigue recovers); then the crank at rest at start_crank_deg
  // and the session clock at 0.
  virtual void rest(double seconds) = 0;
  virtual void prepareSession(double start_crank_deg) = 0;
  // Clears a safety stop after a session ended by one, so the next can run; false when
  // the stop cannot be cleared (e-stop pressed, device lost): the method must end.
  virtual bool clearSafetyStop() = 0;
  virtual std::string describe() const = 0;  // for reports: "virtual cyclist 'typical'"
  // The rig's state between sessions: what prepareSession does not reset (a virtual
  // rider's fatigue and sensor-noise generator), so a run resumed on a new rig object
  // rides on as if never stopped. Nothing when the rig cannot say (a real rig: the person
  // carries their state). Taken after a session, restored before the next.
  virtual std::optional<std::string> saveState() const { return std::nullopt; }
  // Restores a saveState() of the same kind of rig; false (and nothing changed) when the
  // text is not one.
  virtual bool restoreState(const std::string& state) {
    (void)state;
    return false;
  }
};

// How normalised pattern intensity [0, 1] becomes pulses: intensity x the channel's
// configured maximum current at a fixed pulse width and frequency (the user sets the
// maximum per muscle at the rider's comfort and motor threshold).
struct StimulationSettings {
  std::array<double, kStimulationChannels> max_current_mA{100, 100, 100, 100, 100, 100};
  double pulse_width_us = 300.0;
  double frequency_Hz = 40.0;
};

StimulationCommand commandFor(const StimulationSettings& settings,
                              const std::array<double, kMuscleGroupCount>& right,
                              const std::array<double, kMuscleGroupCount>& left);
// The normalised intensity a sent command corresponds to (current / maximum, in [0, 1]).
double intensityOf(const StimulationSettings& settings, const StimulationCommand& command,
                   int channel);

}  // namespace fes::session
