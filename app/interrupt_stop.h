#pragma once
// SIGINT / SIGTERM for a command that stimulates (`fescycle --headless`): the signal
// handler only writes the signal's number into a pipe (async-signal-safe); a watcher
// thread reads it and runs `on_signal` at once -- the caller stops all channels there,
// then requests cancellation. Whatever thread the kernel delivers the signal to, the stop
// runs on the watcher thread, never inside the handler. A second signal while the first
// one's clean exit is under way (the channels are already stopped) ends the process at
// once with the default action. One instance per process at a time.
#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <thread>

namespace fes::app {

class InterruptStop {
 public:
  using Clock = std::chrono::steady_clock;
  // Installs the handlers (the previous ones are restored by the destructor). Fails (an
  // empty error() == false) only when the pipe or the handlers cannot be set up.
  explicit InterruptStop(std::function<void(int signal)> on_signal);
  ~InterruptStop();
  InterruptStop(const InterruptStop&) = delete;
  InterruptStop& operator=(const InterruptStop&) = delete;

  [[nodiscard]] const std::string& error() const { return error_; }
  // 0 until a signal came, then SIGINT or SIGTERM
  [[nodiscard]] int signal() const { return signal_.load(std::memory_order_acquire); }
  // when the watcher received it; when on_signal returned (the stop). stoppedAt() waits
  // for on_signal to return; call either only once signal() != 0.
  [[nodiscard]] Clock::time_point receivedAt() const { return received_at_; }
  [[nodiscard]] Clock::time_point stoppedAt() const;

 private:
  void watch();

  std::function<void(int)> on_signal_;
  std::string error_;
  int pipe_[2] = {-1, -1};
  std::atomic<int> signal_{0};
  std::atomic<bool> stopped_{false};
  Clock::time_point received_at_{};  // written before signal_ is published
  Clock::time_point stopped_at_{};   // written before stopped_ is published
  std::thread thread_;
};

// "SIGINT", "SIGTERM", else "signal N"
std::string signalName(int signal);
// the shell's convention for a process ended by a signal: 128 + N (SIGINT 130, SIGTERM 143)
inline int exitCodeFor(int signal) { return 128 + signal; }

}  // namespace fes::app
