#include "dds/dds_crank_sensor.h"

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "dds/latest_sample.h"
#include "device_bus.h"

namespace fes::devices {
namespace dds = eprosima::fastdds::dds;

class DdsCrankSensor::Listener final : public dds::DataReaderListener {
 public:
  struct Newest {
    fescycle::msg::CrankState state;
    dds::InstanceHandle_t writer;
  };

  void on_data_available(dds::DataReader* reader) override {
    fescycle::msg::CrankState state;
    dds::SampleInfo info;
    while (reader->take_next_sample(&state, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      received.fetch_add(1, std::memory_order_relaxed);
      const auto previous = newest.load();
      // a new writer (the rig restarted) starts its own sequence
      if (previous && previous->sample.writer == info.publication_handle &&
          state.sequence_number() <= previous->sample.state.sequence_number()) {
        discarded.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      newest.store({state, info.publication_handle}, LatestSample<Newest>::Clock::now());
    }
  }
  void on_requested_deadline_missed(dds::DataReader*,
                                    const dds::RequestedDeadlineMissedStatus&) override {
    deadlines_missed.fetch_add(1, std::memory_order_relaxed);
  }
  void on_liveliness_changed(dds::DataReader*,
                             const dds::LivelinessChangedStatus& status) override {
    alive_writers.store(status.alive_count, std::memory_order_release);
  }
  void on_subscription_matched(dds::DataReader*,
                               const dds::SubscriptionMatchedStatus& status) override {
    matched_writers.store(status.current_count, std::memory_order_release);
  }

  LatestSample<Newest> newest;
  std::atomic<int> matched_writers{0};
  std::atomic<int> alive_writers{0};
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> discarded{0};
  std::atomic<std::uint64_t> deadlines_missed{0};
};

DdsCrankSensor::DdsCrankSensor(DdsBus& bus, const WallSessionClock& clock)
    : bus_(bus), clock_(clock), listener_(std::make_unique<Listener>()) {}

Result<std::unique_ptr<DdsCrankSensor>> DdsCrankSensor::create(DdsBus& bus,
                                                               const WallSessionClock& clock) {
  std::unique_ptr<DdsCrankSensor> sensor(new DdsCrankSensor(bus, clock));
  sensor->reader_ = bus.createReader(BusTopic::crank_state, sensor->listener_.get());
  if (sensor->reader_ == nullptr) return Error{"DDS: cannot create the crank state reader"};
  return sensor;
}

DdsCrankSensor::~DdsCrankSensor() { bus_.deleteReader(reader_); }

std::optional<session::CrankReading> DdsCrankSensor::latest() {
  const auto newest = listener_->newest.load();
  if (!newest || listener_->alive_writers.load(std::memory_order_acquire) == 0) return std::nullopt;
  // the reader's deadline, checked here too: the event comes from a timer thread that a
  // loaded machine may run late
  const auto now = LatestSample<Listener::Newest>::Clock::now();
  if (now - newest->arrived > kCrankDeadline) return std::nullopt;
  session::CrankReading reading;
  reading.time_s = clock_.secondsAt(newest->arrived);
  reading.crank_angle_deg = newest->sample.state.crank_angle_deg();
  reading.cadence_rpm = newest->sample.state.cadence_rpm();
  return reading;
}

DdsCrankSensor::Stats DdsCrankSensor::stats() const {
  Stats s;
  s.matched_writers = listener_->matched_writers.load(std::memory_order_acquire);
  s.alive_writers = listener_->alive_writers.load(std::memory_order_acquire);
  s.received = listener_->received.load(std::memory_order_relaxed);
  s.discarded = listener_->discarded.load(std::memory_order_relaxed);
  s.deadlines_missed = listener_->deadlines_missed.load(std::memory_order_relaxed);
  if (const auto newest = listener_->newest.load()) {
    s.newest_rig_time_s = newest->sample.state.time_s();
    s.newest_sequence = newest->sample.state.sequence_number();
  }
  return s;
}

}  // namespace fes::devices
