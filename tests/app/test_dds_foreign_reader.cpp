// A third party's reader of the crank stream, written from devices/README.md alone (issue 16,
// acceptance 5): no FES Cycle header (only the tests' child-process and domain helpers of
// tests/support), no type generated from the project's IDL. The crank-state
// type is hand-written below as a Fast DDS TopicDataType with its own CDR (de)serialisation of
// the README's layout {double time_s, double crank_angle_deg, double cadence_rpm,
// uint64 sequence_number}, CDR_LE, @final, keyless. The fescycle-bike-sim binary runs as a
// child on its own domain with the loopback profile; the reader uses the README's QoS.
//
// What the README did not say (found while writing this reader without the sources):
// - How to run fescycle-bike-sim: its options are not in devices/README.md (only the stim
//   bridge's `--domain` / `--dds-profile` are). Taken from `fescycle-bike-sim --help`, the one
//   thing read besides the README: `--domain N` (0-232), `--dds-profile FILE`, `--duration S`.
// - Whether the bike publishes crank state before a controller starts a session (it does:
//   this test sends no session control).
// - That the crank payload is exactly 36 bytes (4-byte encapsulation + 4 x 8) was inferred
//   from the CDR rules; the README gives no byte offsets or a sample payload.
// - The default `--dds-profile` path in `--help` is relative (resources/dds/loopback.xml);
//   the README does not say relative to what, so the test passes the absolute path.
// - How the bike-sim ends: the README gives the stim bridge's SIGTERM behaviour (exit 0) but
//   not the bike-sim's; this test expects the same (observed: exit 0).
// - time_s is not strictly increasing: now and then (0 to 39 of 400 seen) a sample repeats
//   the previous one's time, angle and cadence under a new sequence number. The README does
//   not say a reader may see that (nor time_s's step, seen 1/280 s, or the angle's, seen
//   360/1024 deg), so the test asserts time never goes backwards and keeps wall-clock pace.

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/core/policy/QosPolicies.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/child_process.h"
#include "../support/dds_domains.h"

namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// Own domain (tests/support/dds_domains.h: no other DDS test uses it; ctest runs tests in
// parallel).
const int kDomain = fes::testing::ddsDomainFor(fes::testing::kForeignReaderDomains);
constexpr const char* kCrankTopic = "rt/fescycle/crank_state";
constexpr const char* kCrankTypeName = "fescycle::msg::dds_::CrankState_";

// One crank sample in the README's member order.
struct CrankSample {
  double time_s = 0.0;
  double crank_angle_deg = 0.0;
  double cadence_rpm = 0.0;
  std::uint64_t sequence_number = 0;
};

constexpr std::uint32_t kEncapsulationBytes = 4;
constexpr std::uint32_t kBodyBytes = 3 * 8 + 8;  // three float64, one uint64; all 8-aligned
constexpr std::uint32_t kPayloadBytes = kEncapsulationBytes + kBodyBytes;

// Reads an 8-byte CDR value at `offset` of the body in the payload's byte order.
template <typename T>
T readCdr8(const unsigned char* body, std::size_t offset, bool little_endian) {
  static_assert(sizeof(T) == 8);
  unsigned char bytes[8];
  std::memcpy(bytes, body + offset, 8);
  const bool host_little = (std::endian::native == std::endian::little);
  if (little_endian != host_little) std::reverse(std::begin(bytes), std::end(bytes));
  T value;
  std::memcpy(&value, bytes, 8);
  return value;
}

template <typename T>
void writeCdr8LE(unsigned char* body, std::size_t offset, T value) {
  static_assert(sizeof(T) == 8);
  unsigned char bytes[8];
  std::memcpy(bytes, &value, 8);
  if (std::endian::native != std::endian::little) std::reverse(std::begin(bytes), std::end(bytes));
  std::memcpy(body + offset, bytes, 8);
}

// The crank-state type, by hand: plain CDR (XCDR1) of a final, keyless struct.
class ForeignCrankStateType final : public dds::TopicDataType {
 public:
  ForeignCrankStateType() {
    setName(kCrankTypeName);
    m_typeSize = kPayloadBytes;
    m_isGetKeyDefined = false;
    // No XTypes type object of our own: matching is by type name, as the README describes.
    auto_fill_type_object(false);
    auto_fill_type_information(false);
  }

  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    if (payload->max_size < kPayloadBytes) return false;
    const auto& sample = *static_cast<const CrankSample*>(data);
    unsigned char* out = payload->data;
    out[0] = 0x00;  // encapsulation id CDR_LE = 0x0001, big-endian on the wire
    out[1] = 0x01;
    out[2] = 0x00;  // options
    out[3] = 0x00;
    unsigned char* body = out + kEncapsulationBytes;
    writeCdr8LE(body, 0, sample.time_s);
    writeCdr8LE(body, 8, sample.crank_angle_deg);
    writeCdr8LE(body, 16, sample.cadence_rpm);
    writeCdr8LE(body, 24, sample.sequence_number);
    payload->encapsulation = CDR_LE;
    payload->length = kPayloadBytes;
    return true;
  }

  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    if (payload->length < kPayloadBytes || payload->data == nullptr) {
      ++rejected_payloads;
      return false;
    }
    const unsigned char* in = payload->data;
    const unsigned encapsulation = (unsigned{in[0]} << 8U) | unsigned{in[1]};
    if (encapsulation != CDR_LE && encapsulation != CDR_BE) {  // PL_CDR would be a mutable type
      ++rejected_payloads;
      return false;
    }
    const bool little = (encapsulation == CDR_LE);
    const unsigned char* body = in + kEncapsulationBytes;
    auto& sample = *static_cast<CrankSample*>(data);
    sample.time_s = readCdr8<double>(body, 0, little);
    sample.crank_angle_deg = readCdr8<double>(body, 8, little);
    sample.cadence_rpm = readCdr8<double>(body, 16, little);
    sample.sequence_number = readCdr8<std::uint64_t>(body, 24, little);
    last_payload_length = payload->length;
    return true;
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void*) override {
    return [] { return kPayloadBytes; };
  }
  void* createData() override { return new CrankSample(); }
  void deleteData(void* data) override { delete static_cast<CrankSample*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }  // keyless

  // Written by Fast DDS's receive thread, read after the reader is gone.
  std::uint64_t rejected_payloads = 0;
  std::uint32_t last_payload_length = 0;
};

struct Received {
  CrankSample sample;
  Clock::time_point arrival;
};

class CrankListener final : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* reader) override {
    CrankSample sample;
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const std::lock_guard lock(mutex_);
      received_.push_back({sample, Clock::now()});
      changed_.notify_all();
    }
  }
  void on_subscription_matched(dds::DataReader*,
                               const dds::SubscriptionMatchedStatus& status) override {
    const std::lock_guard lock(mutex_);
    matched_ = status.current_count;
    changed_.notify_all();
  }

  bool waitMatched(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [this] { return matched_ > 0; });
  }
  bool waitSamples(std::size_t count, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return received_.size() >= count; });
  }
  std::vector<Received> received() {
    const std::lock_guard lock(mutex_);
    return received_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Received> received_;
  int matched_ = 0;
};

TEST(DdsForeignReader, ReceivesTheCrankStreamFromTheReadmeAlone) {
  const std::set<std::string> shm_before = fes::testing::fastDdsShmEntries();
  const std::string profile = std::string(FES_RESOURCES_DIR) + "/dds/loopback.xml";
  const std::string log_path = (std::filesystem::temp_directory_path() /
                                ("fes_foreign_reader_" + std::to_string(getpid()) + ".log"))
                                   .string();

  // --duration is a backstop: the child ends by itself even if this process dies.
  fes::testing::ChildProcess bike({FES_BIKE_SIM_BIN, "--domain", std::to_string(kDomain),
                                   "--dds-profile", profile, "--duration", "30"},
                                  fes::testing::ChildOutput::to_log_file, log_path);
  ASSERT_TRUE(bike.started()) << "could not start " << FES_BIKE_SIM_BIN;

  CrankListener listener;  // outlives the participant (declared before its guard)
  auto* factory = dds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(factory->load_XML_profiles_file(profile), ReturnCode_t::RETCODE_OK) << profile;
  dds::DomainParticipant* participant =
      factory->create_participant_with_profile(kDomain, "fescycle_participant");
  ASSERT_NE(participant, nullptr) << "profile fescycle_participant in " << profile;
  struct ParticipantGuard {
    dds::DomainParticipantFactory* factory;
    dds::DomainParticipant*& participant;
    void release() {
      if (participant == nullptr) return;
      participant->delete_contained_entities();
      factory->delete_participant(participant);
      participant = nullptr;
    }
    ~ParticipantGuard() { release(); }
  } participant_guard{factory, participant};

  auto* crank_type = new ForeignCrankStateType();  // owned by the TypeSupport
  dds::TypeSupport type_support(crank_type);
  ASSERT_EQ(type_support.register_type(participant), ReturnCode_t::RETCODE_OK);
  dds::Topic* topic =
      participant->create_topic(kCrankTopic, kCrankTypeName, dds::TOPIC_QOS_DEFAULT);
  ASSERT_NE(topic, nullptr);
  dds::Subscriber* subscriber = participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  ASSERT_NE(subscriber, nullptr);

  // The README's crank QoS: best effort, keep last 1, volatile, deadline 50 ms, liveliness
  // automatic 1 s, reliability max blocking 5 ms, data sharing off.
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 5'000'000);
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  qos.deadline().period = eprosima::fastrtps::Duration_t(0, 50'000'000);
  qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = eprosima::fastrtps::Duration_t(1, 0);
  qos.data_sharing().off();

  dds::DataReader* reader = subscriber->create_datareader(topic, qos, &listener);
  ASSERT_NE(reader, nullptr);

  // The child's start-up (a loaded 2-core box) is not what is measured: generous.
  const auto match_start = Clock::now();
  const bool matched = listener.waitMatched(8s);
  const double match_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - match_start).count();
  std::printf("foreign reader: matched the crank writer after %.0f ms\n", match_ms);
  EXPECT_TRUE(matched) << "no crank writer matched on domain " << kDomain << "; bike-sim log:\n"
                       << bike.log();

  std::vector<Received> received;
  std::size_t in_window = 0;
  if (matched) {
    listener.waitSamples(1, 2s);
    const auto window_start = Clock::now();
    std::this_thread::sleep_for(2s);
    received = listener.received();
    const auto window_end = Clock::now();
    in_window = static_cast<std::size_t>(std::count_if(
        received.begin(), received.end(),
        [&](const Received& r) { return r.arrival >= window_start && r.arrival <= window_end; }));
    std::printf("foreign reader: %zu samples in the 2 s window (%zu in all)\n", in_window,
                received.size());
  }
  EXPECT_TRUE(bike.running()) << "bike-sim exited early; log:\n" << bike.log();

  // Reader gone before the checks: no more receive-thread writes to crank_type.
  participant_guard.release();
  const int exit_code = bike.stop();
  EXPECT_EQ(exit_code, 0) << "bike-sim on SIGTERM: exit code " << exit_code << "; log:\n"
                          << bike.log();

  ASSERT_GE(in_window, 100U) << "fewer than 100 crank samples in 2 s";
  EXPECT_EQ(crank_type->rejected_payloads, 0U);
  EXPECT_EQ(crank_type->last_payload_length, kPayloadBytes);

  std::uint64_t missing = 0;
  std::size_t repeated_time = 0;
  for (std::size_t i = 0; i < received.size(); ++i) {
    const CrankSample& s = received[i].sample;
    ASSERT_TRUE(std::isfinite(s.crank_angle_deg)) << "sample " << i;
    EXPECT_GE(s.crank_angle_deg, 0.0) << "sample " << i;
    EXPECT_LT(s.crank_angle_deg, 360.0) << "sample " << i;
    EXPECT_TRUE(std::isfinite(s.cadence_rpm)) << "sample " << i << ": " << s.cadence_rpm;
    EXPECT_TRUE(std::isfinite(s.time_s)) << "sample " << i;
    if (i == 0) continue;
    const CrankSample& previous = received[i - 1].sample;
    ASSERT_GT(s.sequence_number, previous.sequence_number) << "sample " << i;
    // Not strictly increasing: the bike-sim sometimes republishes its last state (same time,
    // angle, cadence) under a new sequence number; counted and printed, never backwards.
    EXPECT_GE(s.time_s, previous.time_s) << "sample " << i;
    if (s.time_s == previous.time_s) ++repeated_time;
    missing += s.sequence_number - previous.sequence_number - 1;
  }

  const Received& first = received.front();
  const Received& last = received.back();
  const double wall_s = std::chrono::duration<double>(last.arrival - first.arrival).count();
  const double rig_s = last.sample.time_s - first.sample.time_s;
  const double rate_Hz = static_cast<double>(received.size() - 1) / wall_s;
  std::printf(
      "foreign reader: %zu samples, %.1f Hz measured (README: 200 Hz), %llu sequence gaps, "
      "%zu samples repeating the previous time_s, rig clock %.3f s over %.3f s wall, "
      "seq %llu..%llu, payload %u bytes\n",
      received.size(), rate_Hz, static_cast<unsigned long long>(missing), repeated_time, rig_s,
      wall_s, static_cast<unsigned long long>(first.sample.sequence_number),
      static_cast<unsigned long long>(last.sample.sequence_number),
      crank_type->last_payload_length);
  // The session clock runs in real time on the bike-sim: generous bounds for a loaded box.
  EXPECT_GT(rig_s, 0.5 * wall_s);
  EXPECT_LT(rig_s, 2.0 * wall_s);
  // Generous: a loaded box may delay delivery, but the stream is nowhere near 200 Hz if below 50.
  EXPECT_GT(rate_Hz, 50.0);
  EXPECT_LT(rate_Hz, 400.0);

  const auto added = fes::testing::addedShmEntries(shm_before, fes::testing::fastDdsShmEntries());
  EXPECT_TRUE(added.empty()) << "new in /dev/shm: " << (added.empty() ? "" : added.front());
}

}  // namespace
