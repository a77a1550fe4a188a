#include "dds/dds_qos.h"

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace fes::devices {
namespace dds = eprosima::fastdds::dds;
namespace {

struct TopicQos {
  bool reliable = true;
  int depth = 1;
  std::chrono::milliseconds deadline{0};  // 0: none (sporadic messages)
};

TopicQos qosOf(BusTopic topic) {
  switch (topic) {
    case BusTopic::crank_state:  // only the newest sample matters; a late one is useless
      return {false, 1, kCrankDeadline};
    case BusTopic::stimulation_command:  // the newest command, never lost
      return {true, 1, kCommandDeadline};
    case BusTopic::stimulator_status:
      return {true, 1, kStatusDeadline};
    case BusTopic::session_control:  // sporadic: no deadline; every message delivered
      return {true, 8, std::chrono::milliseconds{0}};
    case BusTopic::heartbeat:
      return {false, 1, kHeartbeatDeadline};
  }
  return {};
}

eprosima::fastrtps::Duration_t durationOf(std::chrono::milliseconds ms) {
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ms.count() / 1000),
                                        static_cast<uint32_t>((ms.count() % 1000) * 1'000'000));
}

template <typename Qos>
void fill(Qos& qos, BusTopic topic) {
  const TopicQos q = qosOf(topic);
  qos.reliability().kind =
      q.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  // a reliable write never waits long for room (stopAll must not block)
  qos.reliability().max_blocking_time = durationOf(std::chrono::milliseconds{5});
  qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = q.depth;
  if (q.deadline.count() > 0) qos.deadline().period = durationOf(q.deadline);
  qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = durationOf(kLivelinessLease);
  qos.liveliness().announcement_period = durationOf(kLivelinessLease / 3);
  // no data sharing (Fast DDS's default for plain types): it would put segments in
  // /dev/shm that a killed process leaves behind; loopback UDP is fast enough at 200 Hz
  qos.data_sharing().off();
}

}  // namespace

const char* topicName(BusTopic topic) {
  switch (topic) {
    case BusTopic::crank_state:
      return "rt/fescycle/crank_state";
    case BusTopic::stimulation_command:
      return "rt/fescycle/stimulation_command";
    case BusTopic::stimulator_status:
      return "rt/fescycle/stimulator_status";
    case BusTopic::session_control:
      return "rt/fescycle/session_control";
    case BusTopic::heartbeat:
      return "rt/fescycle/heartbeat";
  }
  return "";
}

const char* typeName(BusTopic topic) {
  switch (topic) {
    case BusTopic::crank_state:
      return "fescycle::msg::dds_::CrankState_";
    case BusTopic::stimulation_command:
      return "fescycle::msg::dds_::StimulationCommand_";
    case BusTopic::stimulator_status:
      return "fescycle::msg::dds_::StimulatorStatus_";
    case BusTopic::session_control:
      return "fescycle::msg::dds_::SessionControl_";
    case BusTopic::heartbeat:
      return "fescycle::msg::dds_::Heartbeat_";
  }
  return "";
}

dds::DataWriterQos writerQos(BusTopic topic) {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  fill(qos, topic);
  return qos;
}

dds::DataReaderQos readerQos(BusTopic topic) {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  fill(qos, topic);
  return qos;
}

}  // namespace fes::devices
