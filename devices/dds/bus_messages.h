#pragma once
// Between the session's types and the bus's IDL types (devices/idl/device_bus.idl).
#include "device_bus.h"
#include "session/rig_ports.h"

namespace fes::devices {

fescycle::msg::StimulationCommand toMessage(const session::StimulationCommand& command,
                                            std::uint64_t sequence_number);
session::StimulationCommand fromMessage(const fescycle::msg::StimulationCommand& message);
// a status's applied pulses as a session command
session::StimulationCommand appliedOf(const fescycle::msg::StimulatorStatus& status);
void setApplied(fescycle::msg::StimulatorStatus& status,
                const session::StimulationCommand& command);
bool stimulates(const session::StimulationCommand& command);

}  // namespace fes::devices
