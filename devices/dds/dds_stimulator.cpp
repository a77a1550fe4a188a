#include "dds/dds_stimulator.h"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "dds/bus_messages.h"
#include "dds/dds_qos.h"
#include "dds/latest_sample.h"

namespace fes::devices {
namespace dds = eprosima::fastdds::dds;

class DdsStimulator::StatusListener final : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* reader) override {
    fescycle::msg::StimulatorStatus status;
    dds::SampleInfo info;
    while (reader->take_next_sample(&status, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) latest.store(status, LatestSample<int>::Clock::now());
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    matched.store(s.current_count, std::memory_order_release);
  }
  LatestSample<fescycle::msg::StimulatorStatus> latest;
  std::atomic<int> matched{0};
};

class DdsStimulator::CommandListener final : public dds::DataWriterListener {
 public:
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
    matched.store(s.current_count, std::memory_order_release);
  }
  std::atomic<int> matched{0};
};

DdsStimulator::DdsStimulator(DdsBus& bus)
    : bus_(bus),
      status_listener_(std::make_unique<StatusListener>()),
      command_listener_(std::make_unique<CommandListener>()) {}

Result<std::unique_ptr<DdsStimulator>> DdsStimulator::create(DdsBus& bus) {
  std::unique_ptr<DdsStimulator> s(new DdsStimulator(bus));
  s->writer_ = bus.createWriter(BusTopic::stimulation_command, s->command_listener_.get());
  s->status_reader_ = bus.createReader(BusTopic::stimulator_status, s->status_listener_.get());
  if (s->writer_ == nullptr || s->status_reader_ == nullptr) {
    return Error{"DDS: cannot create the stimulation command writer / status reader"};
  }
  return s;
}

DdsStimulator::~DdsStimulator() {
  bus_.deleteReader(status_reader_);
  bus_.deleteWriter(writer_);
}

bool DdsStimulator::publish(const session::StimulationCommand& command) {
  fescycle::msg::StimulationCommand message =
      toMessage(command, sequence_.fetch_add(1, std::memory_order_relaxed) + 1);
  return writer_->write(&message);
}

bool DdsStimulator::apply(const session::StimulationCommand& command) {
  if (matchedCommandReaders() == 0) return false;
  return publish(command);
}

void DdsStimulator::stopAll() {
  session::StimulationCommand off;
  off.channels = {};
  publish(off);
}

std::optional<fescycle::msg::StimulatorStatus> DdsStimulator::latestStatus() const {
  const auto s = status_listener_->latest.load();
  if (!s) return std::nullopt;
  return s->sample;
}

std::optional<std::chrono::steady_clock::duration> DdsStimulator::statusAge() const {
  const auto s = status_listener_->latest.load();
  if (!s) return std::nullopt;
  return std::chrono::steady_clock::now() - s->arrived;
}

std::string DdsStimulator::deviceFault() const {
  const auto s = status_listener_->latest.load();
  if (!s || std::chrono::steady_clock::now() - s->arrived > kStatusDeadline) {
    return "stimulator not responding";
  }
  if (!s->sample.stop_reason().empty()) return s->sample.stop_reason();
  if (s->sample.electrode_fault()) return "electrode fault";
  if (s->sample.connection_fault()) return "stimulator connection fault";
  return {};
}

std::string DdsStimulator::describe() const {
  return "stimulator on DDS domain " + std::to_string(bus_.domain());
}

int DdsStimulator::matchedCommandReaders() const {
  return command_listener_->matched.load(std::memory_order_acquire);
}
int DdsStimulator::matchedStatusWriters() const {
  return status_listener_->matched.load(std::memory_order_acquire);
}

}  // namespace fes::devices
