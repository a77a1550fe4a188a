#include "session/stop_cause.h"

namespace fes::session {

const char* toString(StopCause cause) {
  switch (cause) {
    case StopCause::none:
      return "";
    case StopCause::emergency_stop:
      return "emergency stop";
    case StopCause::stale_crank_data:
      return "stale crank data";
    case StopCause::crank_stall:
      return "crank stall";
    case StopCause::lost_device:
      return "lost device";
    case StopCause::device_fault:
      return "device fault";
    case StopCause::controller_lapse:
      return "controller lapse";
    case StopCause::refused:
      return "the stimulator refused the command";
    case StopCause::cancelled:
      return "cancelled";
  }
  return "unknown stop cause";
}

}  // namespace fes::session
