#include "dds/dds_bus.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <mutex>

#include "dds/bus_types.h"
#include "safety/real_time_thread.h"

namespace fes::devices {
namespace dds = eprosima::fastdds::dds;
namespace {

constexpr const char* kParticipantProfile = "fescycle_participant";

dds::TypeSupport typeOf(BusTopic topic) {
  switch (topic) {
    case BusTopic::crank_state:
      return dds::TypeSupport(new CrankStateType());
    case BusTopic::stimulation_command:
      return dds::TypeSupport(new StimulationCommandType());
    case BusTopic::stimulator_status:
      return dds::TypeSupport(new StimulatorStatusType());
    case BusTopic::session_control:
      return dds::TypeSupport(new SessionControlType());
    case BusTopic::heartbeat:
      return dds::TypeSupport(new HeartbeatType());
  }
  return {};
}

// the factory's XML profiles are process-wide: load each file once
std::mutex profiles_mutex;

}  // namespace

Result<std::unique_ptr<DdsBus>> DdsBus::create(const DdsOptions& options) {
  dds::DomainParticipantFactory* factory = dds::DomainParticipantFactory::get_instance();
  {
    std::lock_guard lock(profiles_mutex);
    if (factory->load_XML_profiles_file(options.profile_path) != ReturnCode_t::RETCODE_OK) {
      return Error{"--dds-profile: '" + options.profile_path +
                   "' is not a Fast DDS XML profile file"};
    }
  }
  std::unique_ptr<DdsBus> bus(new DdsBus());
  bus->domain_ = options.domain;
  // Fast DDS starts its receive, event and discovery threads here: inside the scope they
  // inherit SCHED_FIFO (when permitted), so a busy machine cannot hold back the crank
  // stream or a command past its deadline (devices/safety/real_time_thread.h)
  const RealTimeThreadScope bus_threads(kBusThreadPriority);
  bus->participant_ = factory->create_participant_with_profile(
      static_cast<dds::DomainId_t>(options.domain), kParticipantProfile);
  if (bus->participant_ == nullptr) {
    return Error{"--dds-profile: '" + options.profile_path +
                 "' has no usable participant profile '" + kParticipantProfile + "' (domain " +
                 std::to_string(options.domain) + ")"};
  }
  for (int t = 0; t < kBusTopicCount; ++t) {
    const auto topic = static_cast<BusTopic>(t);
    dds::TypeSupport type = typeOf(topic);
    if (type.register_type(bus->participant_, typeName(topic)) != ReturnCode_t::RETCODE_OK) {
      return Error{std::string("DDS: cannot register type ") + typeName(topic)};
    }
    bus->topics_[t] =
        bus->participant_->create_topic(topicName(topic), typeName(topic), dds::TOPIC_QOS_DEFAULT);
    if (bus->topics_[t] == nullptr) {
      return Error{std::string("DDS: cannot create topic ") + topicName(topic)};
    }
  }
  bus->publisher_ = bus->participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  bus->subscriber_ = bus->participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (bus->publisher_ == nullptr || bus->subscriber_ == nullptr) {
    return Error{"DDS: cannot create the publisher / subscriber"};
  }
  return bus;
}

DdsBus::~DdsBus() { destroy(); }

void DdsBus::destroy() {
  if (participant_ == nullptr) return;
  // listeners first, so that no callback runs into an object being destroyed
  if (publisher_ != nullptr) {
    std::vector<dds::DataWriter*> writers;
    publisher_->get_datawriters(writers);
    for (dds::DataWriter* w : writers) w->set_listener(nullptr);
  }
  if (subscriber_ != nullptr) {
    std::vector<dds::DataReader*> readers;
    subscriber_->get_datareaders(readers);
    for (dds::DataReader* r : readers) r->set_listener(nullptr);
  }
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  participant_ = nullptr;
}

dds::DataWriter* DdsBus::createWriter(BusTopic topic, dds::DataWriterListener* listener) {
  const RealTimeThreadScope bus_threads(kBusThreadPriority);  // as in create()
  return publisher_->create_datawriter(topics_[static_cast<int>(topic)], writerQos(topic), listener,
                                       dds::StatusMask::all());
}

dds::DataReader* DdsBus::createReader(BusTopic topic, dds::DataReaderListener* listener) {
  const RealTimeThreadScope bus_threads(kBusThreadPriority);  // as in create()
  return subscriber_->create_datareader(topics_[static_cast<int>(topic)], readerQos(topic),
                                        listener, dds::StatusMask::all());
}

void DdsBus::deleteWriter(dds::DataWriter* writer) {
  if (writer == nullptr) return;
  writer->set_listener(nullptr);
  publisher_->delete_datawriter(writer);
}

}  // namespace fes::devices

namespace fes::devices {

void DdsBus::deleteReader(eprosima::fastdds::dds::DataReader* reader) {
  if (reader == nullptr) return;
  reader->set_listener(nullptr);
  subscriber_->delete_datareader(reader);
}

}  // namespace fes::devices
