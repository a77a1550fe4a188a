#pragma once
// The bus's types as its DataReaders deserialize them: fastddsgen's <Type>PubSubType,
// except that a payload fastcdr refuses with any of its exceptions is a sample that does
// not deserialize (the reader drops it). The generated deserialize catches only
// NotEnoughMemoryException; a payload whose first byte is not 0 or whose encapsulation
// kind is unknown throws BadParamException, and Fast DDS does not catch it either: one
// such sample from anyone on the domain ended the receiving program (std::terminate on
// the listener thread). Found by tests/fuzz/fuzz_dds_samples.
#include <fastcdr/exceptions/Exception.h>

#include "device_busPubSubTypes.h"

namespace fes::devices {

template <class Generated>
class CheckedPubSubType final : public Generated {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Generated::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }
};

using CrankStateType = CheckedPubSubType<fescycle::msg::CrankStatePubSubType>;
using StimulationCommandType = CheckedPubSubType<fescycle::msg::StimulationCommandPubSubType>;
using StimulatorStatusType = CheckedPubSubType<fescycle::msg::StimulatorStatusPubSubType>;
using SessionControlType = CheckedPubSubType<fescycle::msg::SessionControlPubSubType>;
using HeartbeatType = CheckedPubSubType<fescycle::msg::HeartbeatPubSubType>;

}  // namespace fes::devices
