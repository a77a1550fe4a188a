#pragma once
// A fixed-capacity FIFO of items in flight (commands on their way to the muscles, sensor
// readings on their way to the controller). No allocation after construction, so the
// physics loop stays allocation-free.
#include <array>
#include <cstddef>

namespace fes::devices {

template <class T, std::size_t N>
class TimedQueue {
 public:
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == N; }
  std::size_t size() const { return size_; }
  const T& front() const { return items_[head_]; }
  void pop() {
    head_ = (head_ + 1) % N;
    --size_;
  }
  // The caller makes room first (pop) when full.
  void push(const T& item) {
    items_[(head_ + size_) % N] = item;
    ++size_;
  }
  void clear() { head_ = size_ = 0; }

 private:
  std::array<T, N> items_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace fes::devices
