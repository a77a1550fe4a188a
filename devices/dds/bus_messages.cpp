#include "dds/bus_messages.h"

#include <algorithm>

namespace fes::devices {

fescycle::msg::StimulationCommand toMessage(const session::StimulationCommand& command,
                                            std::uint64_t sequence_number) {
  fescycle::msg::StimulationCommand m;
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    m.channels()[c].current_mA(command.channels[c].current_mA);
    m.channels()[c].pulse_width_us(command.channels[c].pulse_width_us);
  }
  m.frequency_Hz(command.frequency_Hz);
  m.sequence_number(sequence_number);
  return m;
}

session::StimulationCommand fromMessage(const fescycle::msg::StimulationCommand& message) {
  session::StimulationCommand command;
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    command.channels[c] = {message.channels()[c].current_mA(),
                           message.channels()[c].pulse_width_us()};
  }
  command.frequency_Hz = message.frequency_Hz();
  return command;
}

session::StimulationCommand appliedOf(const fescycle::msg::StimulatorStatus& status) {
  session::StimulationCommand command;
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    command.channels[c] = {status.applied()[c].current_mA(), status.applied()[c].pulse_width_us()};
  }
  command.frequency_Hz = status.applied_frequency_Hz();
  return command;
}

void setApplied(fescycle::msg::StimulatorStatus& status,
                const session::StimulationCommand& command) {
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    status.applied()[c].current_mA(command.channels[c].current_mA);
    status.applied()[c].pulse_width_us(command.channels[c].pulse_width_us);
  }
  status.applied_frequency_Hz(command.frequency_Hz);
}

bool stimulates(const session::StimulationCommand& command) {
  return std::any_of(
      command.channels.begin(), command.channels.end(),
      [](const session::ChannelPulse& p) { return p.current_mA > 0.0 && p.pulse_width_us > 0.0; });
}

}  // namespace fes::devices
