#pragma once
// The session clock of a real rig: wall time (steady, never jumps) since the session began;
// waiting sleeps. Any thread may read it.
#include <atomic>
#include <chrono>

#include "session/rig_ports.h"

namespace fes::devices {

class WallSessionClock final : public session::SessionClock {
 public:
  using Clock = std::chrono::steady_clock;
  WallSessionClock() { restart(); }
  double now_s() const override { return secondsAt(Clock::now()); }
  void waitUntil(double time_s) override;
  // session time 0 = now
  void restart() {
    origin_ns_.store(Clock::now().time_since_epoch().count(), std::memory_order_release);
  }
  // the session time of a steady-clock instant (negative before the session began)
  double secondsAt(Clock::time_point t) const {
    const auto origin =
        Clock::time_point(Clock::duration(origin_ns_.load(std::memory_order_acquire)));
    return std::chrono::duration<double>(t - origin).count();
  }

 private:
  std::atomic<Clock::rep> origin_ns_{0};
};

}  // namespace fes::devices
