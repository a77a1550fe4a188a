#pragma once
// The newest sample a DDS listener received, and when: the listener stores and returns at
// once (a short lock, no waiting on anything else); the reader's thread copies it out.
#include <chrono>
#include <mutex>
#include <optional>

namespace fes::devices {

template <typename T>
class LatestSample {
 public:
  using Clock = std::chrono::steady_clock;
  struct Stamped {
    T sample;
    Clock::time_point arrived;
  };

  void store(const T& sample, Clock::time_point arrived) {
    std::lock_guard lock(mutex_);
    latest_ = Stamped{sample, arrived};
  }
  std::optional<Stamped> load() const {
    std::lock_guard lock(mutex_);
    return latest_;
  }
  void clear() {
    std::lock_guard lock(mutex_);
    latest_.reset();
  }

 private:
  mutable std::mutex mutex_;
  std::optional<Stamped> latest_;
};

}  // namespace fes::devices
