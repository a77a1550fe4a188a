#pragma once
// A stimulator as hardware (or a simulation of it) is: it applies the pulses it is told
// and stops when told. Deliberately NOT a session::Stimulator: the only class that turns
// a StimulatorDevice into the session::Stimulator a session is given is the SafetyLayer
// (safety_layer.h), so a raw device cannot reach a session, by the type system.
// Implementations: the virtual cyclist's simulated stimulator, the DDS stimulator proxy
// (devices/dds), the RehaStim1 serial driver (devices/rehastim).
#include <string>

#include "session/rig_ports.h"

namespace fes::devices {

// What a device reports while its emergency stop holds it (its button, or an e-stop on the
// device bus that reached it first).
inline constexpr const char* kDeviceEmergencyStop = "emergency stop";

class StimulatorDevice {
 public:
  virtual ~StimulatorDevice() = default;
  // Applies these pulses from now on (already inside the safety limits when called by the
  // layer). False when the device refused it or is lost; the layer then stops and latches.
  virtual bool apply(const session::StimulationCommand& command) = 0;
  // All channels to zero at once. Any thread; must never block or wait on I/O for long.
  virtual void stopAll() = 0;
  // A fault the device reports by itself (electrode, connection, its own e-stop button),
  // or "" while none. The layer polls it and latches "device fault: <text>", except for
  // kDeviceEmergencyStop, which it latches as an emergency stop (the same stop, whichever
  // of the device's report and the bus's e-stop message arrives first).
  virtual std::string deviceFault() const { return {}; }
  // For reports: "virtual cyclist's stimulator", "RehaStim1 on /dev/ttyUSB0".
  virtual std::string describe() const = 0;
};

}  // namespace fes::devices
