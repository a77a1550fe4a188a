#pragma once
// The topics of the device bus and their QoS (documented for other vendors in
// devices/README.md; change both together).
#include <chrono>

namespace eprosima::fastdds::dds {
class DataWriterQos;
class DataReaderQos;
}  // namespace eprosima::fastdds::dds

namespace fes::devices {

enum class BusTopic {
  crank_state,
  stimulation_command,
  stimulator_status,
  session_control,
  heartbeat
};
inline constexpr int kBusTopicCount = 5;

// "rt/fescycle/crank_state" (ROS 2's prefix: a ROS 2 node sees /fescycle/crank_state)
const char* topicName(BusTopic topic);
// "fescycle::msg::dds_::CrankState_"
const char* typeName(BusTopic topic);

// Rates the rig and the controller keep, and the deadlines that catch a lapse of them.
inline constexpr std::chrono::milliseconds kCrankPeriod{5};        // 200 Hz
inline constexpr std::chrono::milliseconds kCrankDeadline{50};     // 10 periods missed
inline constexpr std::chrono::milliseconds kCommandDeadline{100};  // controller sends every 25 ms
inline constexpr std::chrono::milliseconds kStatusPeriod{50};      // 20 Hz
inline constexpr std::chrono::milliseconds kStatusDeadline{200};   // 4 periods missed
inline constexpr std::chrono::milliseconds kHeartbeatPeriod{100};  // 10 Hz
inline constexpr std::chrono::milliseconds kHeartbeatDeadline{500};
inline constexpr std::chrono::milliseconds kLivelinessLease{1000};  // AUTOMATIC, every writer

eprosima::fastdds::dds::DataWriterQos writerQos(BusTopic topic);
eprosima::fastdds::dds::DataReaderQos readerQos(BusTopic topic);

}  // namespace fes::devices
