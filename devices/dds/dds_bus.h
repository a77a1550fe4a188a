#pragma once
// One DomainParticipant on the FES Cycle device bus: made from the XML profile of
// DdsOptions (participant profile "fescycle_participant"), the five topics registered,
// and readers / writers with the bus's QoS (dds_qos.h). Readers and writers are deleted
// with the bus, listeners detached first (a listener must outlive its entity).
#include <memory>
#include <string>

#include "core/result.h"
#include "dds/dds_options.h"
#include "dds/dds_qos.h"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
class DataWriter;
class DataReader;
class DataWriterListener;
class DataReaderListener;
}  // namespace eprosima::fastdds::dds

namespace fes::devices {

class DdsBus {
 public:
  // Fails (one line) when the profile does not load or the participant cannot be made.
  static Result<std::unique_ptr<DdsBus>> create(const DdsOptions& options);
  ~DdsBus();
  DdsBus(const DdsBus&) = delete;
  DdsBus& operator=(const DdsBus&) = delete;

  // With the topic's QoS; the listener (may be null) gets every status of the entity.
  // Null when Fast DDS refuses (reported on stderr by Fast DDS).
  eprosima::fastdds::dds::DataWriter* createWriter(
      BusTopic topic, eprosima::fastdds::dds::DataWriterListener* listener = nullptr);
  eprosima::fastdds::dds::DataReader* createReader(
      BusTopic topic, eprosima::fastdds::dds::DataReaderListener* listener);
  // Deletes one entity now (a sensor unplugged: --disconnect-at); its listener is detached.
  void deleteWriter(eprosima::fastdds::dds::DataWriter* writer);
  void deleteReader(eprosima::fastdds::dds::DataReader* reader);

  int domain() const { return domain_; }

 private:
  DdsBus() = default;
  void destroy();

  int domain_ = 0;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::Topic* topics_[kBusTopicCount] = {};
};

}  // namespace fes::devices
