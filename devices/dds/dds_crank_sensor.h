#pragma once
// The controller's crank sensor on the bus: the newest rt/fescycle/crank_state sample,
// stamped on the controller's session clock at its arrival. Nothing when no sample
// arrived within the crank deadline (50 ms), or no live writer is matched: the safety
// layer then stops stimulation as for stale data. Duplicates and samples older than the
// newest (reordered) are discarded.
//
// Threads: the listener (Fast DDS's thread) only stores; latest() on any thread.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>

#include "core/result.h"
#include "dds/dds_bus.h"
#include "dds/wall_clock.h"
#include "session/rig_ports.h"

namespace fes::devices {

class DdsCrankSensor final : public session::CrankSensor {
 public:
  static Result<std::unique_ptr<DdsCrankSensor>> create(DdsBus& bus, const WallSessionClock& clock);
  ~DdsCrankSensor() override;
  DdsCrankSensor(const DdsCrankSensor&) = delete;
  DdsCrankSensor& operator=(const DdsCrankSensor&) = delete;

  std::optional<session::CrankReading> latest() override;

  struct Stats {
    int matched_writers = 0;
    int alive_writers = 0;
    std::uint64_t received = 0;   // samples taken from the reader
    std::uint64_t discarded = 0;  // duplicates and reordered (older than the newest)
    std::uint64_t deadlines_missed = 0;
    double newest_rig_time_s = 0.0;  // the rig's own time_s of the newest sample
    std::uint64_t newest_sequence = 0;
  };
  Stats stats() const;

 private:
  class Listener;
  DdsCrankSensor(DdsBus& bus, const WallSessionClock& clock);

  DdsBus& bus_;
  const WallSessionClock& clock_;
  std::unique_ptr<Listener> listener_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace fes::devices
