#pragma once
// Why a session's stimulation stopped before its planned end, as a type the method decides
// on (pipeline.h, RiddenSession): the stimulator port reports it with its text
// (Stimulator::stopCause, stopReason) and the session runner copies both into the
// Recording. The text is for people and never parsed; decisions switch on this.
namespace fes::session {

enum class StopCause {
  none,              // not stopped (or not yet)
  emergency_stop,    // pressed, a signal, or the stimulator's own stop: the user's to release
  stale_crank_data,  // no fresh crank reading within the layer's timeout
  crank_stall,       // stimulating, but the crank stood still: the rider's response
  lost_device,       // the device refused a command (gone from the bus or the cable)
  device_fault,      // the device reported a fault of its own (an electrode off)
  controller_lapse,  // the controller stopped sending for longer than the watchdog allows
  refused,           // the stimulator refused a command and gave no cause
  cancelled,         // the session was cancelled with no safety stop in force
};

// The cause in words, the head of a stop reason ("stale crank data", or with the
// stimulator's detail "device fault: electrode off"). "" for none. The texts are stored in
// recordings and shown to people: keep them as they are.
const char* toString(StopCause cause);

}  // namespace fes::session
