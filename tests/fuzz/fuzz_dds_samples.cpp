// Fuzz target: samples arriving on the device bus. The first byte picks the topic's type
// (devices/idl/device_bus.idl), the rest is the serialized payload (encapsulation + CDR)
// a DataReader hands to the type the bus registers (devices/dds/bus_types.h: the
// fastddsgen-generated <Type>PubSubType, exceptions of fastcdr caught). A sample
// that deserializes must serialize back to bytes that deserialize to the same bytes again;
// then it goes where the readers send it:
// - CrankState: a crank reading (as DdsCrankSensor::latest makes it) seen by the safety
//   layer: a non-finite angle or cadence stops stimulation (stale crank data);
// - StimulationCommand: fromMessage, then the stim bridge (StimBridgeCore::onCommand),
//   which refuses a command outside its limits, and the safety layer's clamp;
// - StimulatorStatus: its stop reason as the device's fault, which latches the layer;
// - SessionControl: an emergency stop latches the layer (DdsRig's control listener);
// - Heartbeat: only its round trip (readers compare the role text).
// Whatever the sample, no command outside the configured limits reaches a device.
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "dds/bus_messages.h"
#include "dds/bus_types.h"
#include "fuzz_check.h"
#include "rehastim/stim_bridge_core.h"
#include "safety/safety_layer.h"

namespace msg = fescycle::msg;
namespace session = fes::session;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using fes::fuzz::check;

namespace {

constexpr double kRelEps = 1e-9;

// A device that checks every command it is asked to apply against `limits`.
class CheckingDevice final : public fes::devices::StimulatorDevice {
 public:
  CheckingDevice(std::array<double, session::kStimulationChannels> max_current_mA,
                 double max_pulse_width_us, double max_charge_uC, double min_frequency_Hz,
                 double max_frequency_Hz, const char* who)
      : max_current_mA_(max_current_mA),
        max_pulse_width_us_(max_pulse_width_us),
        max_charge_uC_(max_charge_uC),
        min_frequency_Hz_(min_frequency_Hz),
        max_frequency_Hz_(max_frequency_Hz),
        who_(who) {}
  bool apply(const session::StimulationCommand& command) override {
    bool pulses = false;
    for (std::size_t i = 0; i < command.channels.size(); ++i) {
      const session::ChannelPulse& c = command.channels[i];
      check(std::isfinite(c.current_mA) && c.current_mA >= 0.0 &&
                c.current_mA <= max_current_mA_[i] * (1.0 + kRelEps),
            "a device's current stays in [0, max]",
            [&] { return std::string(who_ + ": " + std::to_string(c.current_mA)); });
      check(std::isfinite(c.pulse_width_us) && c.pulse_width_us >= 0.0 &&
                c.pulse_width_us <= max_pulse_width_us_ * (1.0 + kRelEps),
            "a device's pulse width stays in [0, max]",
            [&] { return std::string(who_ + ": " + std::to_string(c.pulse_width_us)); });
      check(c.current_mA * c.pulse_width_us / 1000.0 <= max_charge_uC_ * (1.0 + kRelEps),
            "a device's charge per pulse stays under the limit", [&] { return std::string(who_); });
      pulses = pulses || (c.current_mA > 0.0 && c.pulse_width_us > 0.0);
    }
    if (pulses) {
      check(std::isfinite(command.frequency_Hz) &&
                command.frequency_Hz >= min_frequency_Hz_ * (1.0 - kRelEps) &&
                command.frequency_Hz <= max_frequency_Hz_ * (1.0 + kRelEps),
            "a stimulating device's frequency stays in the window",
            [&] { return std::string(who_ + ": " + std::to_string(command.frequency_Hz)); });
      stimulating_commands.fetch_add(1, std::memory_order_relaxed);
    }
    return true;
  }
  void stopAll() override {}
  std::string deviceFault() const override { return fault; }
  std::string describe() const override { return who_; }

  std::string fault;  // set before the layer is made; read on the session thread only
  std::atomic<long> stimulating_commands{0};

 private:
  std::array<double, session::kStimulationChannels> max_current_mA_;
  double max_pulse_width_us_, max_charge_uC_, min_frequency_Hz_, max_frequency_Hz_;
  std::string who_;
};

class FixedSensor final : public session::CrankSensor {
 public:
  explicit FixedSensor(session::CrankReading reading) : reading_(reading) {}
  std::optional<session::CrankReading> latest() override { return reading_; }

 private:
  session::CrankReading reading_;
};

// The session's time: the layer is made at 1 s, a command sent at kSendTime_s (the
// ramp then allows 100 mA of rise).
constexpr double kSendTime_s = 1.05;
class SteppedClock final : public session::SessionClock {
 public:
  double now_s() const override { return now; }
  void waitUntil(double time_s) override { now = time_s; }
  double now = 1.0;
};

// The rider's limits, lower than the device's so that the clamp is exercised.
fes::devices::SafetyLimits riderLimits() {
  fes::devices::SafetyLimits limits;
  limits.max_current_mA = {60, 50, 40, 60, 50, 40};
  limits.max_pulse_width_us = 300.0;
  limits.max_charge_per_pulse_uC = 15.0;
  limits.min_frequency_Hz = 20.0;
  limits.max_frequency_Hz = 40.0;
  return limits;
}

session::StimulationCommand quadriceps() {
  session::StimulationCommand c;
  c.channels[0] = {40.0, 250.0};
  c.frequency_Hz = 30.0;
  return c;
}

// A safety layer over a checking device with the rider's limits, one crank reading and
// the device's fault text; send() sends at kSendTime_s.
struct Layer {
  CheckingDevice device;
  FixedSensor sensor;
  SteppedClock clock;
  std::unique_ptr<fes::devices::SafetyLayer> layer;
  Layer(session::CrankReading reading, const std::string& fault)
      : device(riderLimits().max_current_mA, riderLimits().max_pulse_width_us,
               riderLimits().max_charge_per_pulse_uC, riderLimits().min_frequency_Hz,
               riderLimits().max_frequency_Hz, "safety layer"),
        sensor(reading) {
    device.fault = fault;
    auto made = fes::devices::SafetyLayer::create(device, sensor, clock, riderLimits());
    check(made.ok(), "the fuzz target's safety layer is made",
          [&] { return std::string(made.ok() ? "" : made.error()); });
    layer = std::move(made).value();
  }
  bool send(const session::StimulationCommand& command) {
    clock.waitUntil(kSendTime_s);
    return layer->send(command);
  }
};

session::CrankReading freshReading() { return {kSendTime_s, 90.0, 50.0}; }

// One bridge for the whole run: it owns two threads (sender, lapse watchdog).
struct Bridge {
  CheckingDevice device{{126, 126, 126, 126, 126, 126}, 500.0, 1e300, 10.0, 100.0, "stim bridge"};
  std::unique_ptr<fes::devices::StimBridgeCore> core;
  Bridge() {
    auto made = fes::devices::StimBridgeCore::create(device, fes::devices::StimBridgeConfig{});
    check(made.ok(), "the fuzz target's stim bridge is made",
          [&] { return std::string(made.ok() ? "" : made.error()); });
    core = std::move(made).value();
  }
};

// The bridge's limits (StimBridgeConfig's defaults), written out independently.
bool outsideBridgeLimits(const session::StimulationCommand& c) {
  bool pulses = false;
  for (const session::ChannelPulse& p : c.channels) {
    if (!(std::isfinite(p.current_mA) && p.current_mA >= 0.0 && p.current_mA <= 126.0)) {
      return true;
    }
    if (!(std::isfinite(p.pulse_width_us) && p.pulse_width_us >= 0.0 &&
          p.pulse_width_us <= 500.0)) {
      return true;
    }
    pulses = pulses || (p.current_mA > 0.0 && p.pulse_width_us > 0.0);
  }
  return pulses && !(c.frequency_Hz >= 10.0 && c.frequency_Hz <= 100.0);
}

std::vector<uint8_t> bytesOf(const SerializedPayload_t& p) { return {p.data, p.data + p.length}; }

// deserialize as a DataReader does; on success check the round trip
template <class Type, class Message>
bool deserialize(const uint8_t* data, size_t size, Message& out) {
  Type type;
  SerializedPayload_t payload(static_cast<uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<uint32_t>(size);
  if (!type.deserialize(&payload, &out)) return false;

  auto serialize = [&type](Message& m) {
    const uint32_t n = type.getSerializedSizeProvider(&m)();
    SerializedPayload_t p(n);
    check(type.serialize(&m, &p), "a deserialized sample serializes");
    return bytesOf(p);
  };
  const std::vector<uint8_t> first = serialize(out);
  Message again;
  SerializedPayload_t p(static_cast<uint32_t>(first.size()));
  std::memcpy(p.data, first.data(), first.size());
  p.length = static_cast<uint32_t>(first.size());
  check(type.deserialize(&p, &again), "a serialized sample deserializes");
  check(serialize(again) == first, "serialize -> deserialize -> serialize is stable");
  return true;
}

void crankState(const uint8_t* data, size_t size) {
  msg::CrankState state;
  if (!deserialize<fes::devices::CrankStateType>(data, size, state)) return;
  // DdsCrankSensor::latest: the reader's arrival time, the rig's angle and cadence
  Layer l({kSendTime_s, state.crank_angle_deg(), state.cadence_rpm()}, "");
  const bool sent = l.send(quadriceps());
  if (!std::isfinite(state.crank_angle_deg()) || !std::isfinite(state.cadence_rpm())) {
    check(!sent && l.layer->fault() == session::StopCause::stale_crank_data,
          "a non-finite crank reading stops stimulation as stale crank data");
    check(l.device.stimulating_commands.load() == 0, "nothing stimulates on a non-finite reading");
  }
}

void stimulationCommand(const uint8_t* data, size_t size) {
  msg::StimulationCommand message;
  if (!deserialize<fes::devices::StimulationCommandType>(data, size, message)) return;
  const session::StimulationCommand command = fes::devices::fromMessage(message);

  // the controller side: whatever it is asked, the layer forwards only what the limits allow
  Layer l(freshReading(), "");
  (void)l.send(command);

  // the bridge side (fescycle-stim-bridge's listener)
  static Bridge bridge;
  bridge.core->onCommand(command);
  const auto status = bridge.core->status();
  if (outsideBridgeLimits(command)) {
    check(!status.stop_reason.empty(), "the bridge stops on a command outside its limits");
  }
  if (!status.stop_reason.empty()) bridge.core->rearm();
}

void stimulatorStatus(const uint8_t* data, size_t size) {
  msg::StimulatorStatus status;
  if (!deserialize<fes::devices::StimulatorStatusType>(data, size, status)) return;
  // what the applied pulses say is only reported; it never drives a device
  (void)fes::devices::stimulates(fes::devices::appliedOf(status));
  Layer l(freshReading(), status.stop_reason());
  const bool sent = l.send(quadriceps());
  if (!status.stop_reason().empty()) {
    check(!sent && l.layer->latched(), "a status with a stop reason latches the layer");
    check(l.device.stimulating_commands.load() == 0, "nothing stimulates after a device fault");
  } else {
    check(sent && l.device.stimulating_commands.load() == 1,
          "without a fault a valid command is forwarded");
  }
}

void sessionControl(const uint8_t* data, size_t size) {
  msg::SessionControl control;
  if (!deserialize<fes::devices::SessionControlType>(data, size, control)) return;
  Layer l(freshReading(), "");
  if (control.kind() == msg::SESSION_EMERGENCY_STOP) l.layer->emergencyStop();
  const bool sent = l.send(quadriceps());
  if (control.kind() == msg::SESSION_EMERGENCY_STOP) {
    check(!sent && l.layer->fault() == session::StopCause::emergency_stop,
          "an emergency stop on the bus latches the layer");
  }
}

void heartbeat(const uint8_t* data, size_t size) {
  msg::Heartbeat beat;
  if (!deserialize<fes::devices::HeartbeatType>(data, size, beat)) return;
  (void)(beat.sender_role() != "controller");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t* payload = data + 1;
  const size_t n = size - 1;
  switch (data[0] % 5) {
    case 0:
      crankState(payload, n);
      break;
    case 1:
      stimulationCommand(payload, n);
      break;
    case 2:
      stimulatorStatus(payload, n);
      break;
    case 3:
      sessionControl(payload, n);
      break;
    default:
      heartbeat(payload, n);
      break;
  }
  return 0;
}
