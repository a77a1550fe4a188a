#include "dds/wall_clock.h"

#include <thread>

namespace fes::devices {

void WallSessionClock::waitUntil(double time_s) {
  const auto origin =
      Clock::time_point(Clock::duration(origin_ns_.load(std::memory_order_acquire)));
  std::this_thread::sleep_until(
      origin + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(time_s)));
}

}  // namespace fes::devices
