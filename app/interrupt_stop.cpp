#include "interrupt_stop.h"

#include <fcntl.h>
#include <unistd.h>

#include <csignal>
#include <cstring>

namespace fes::app {
namespace {

std::atomic<int> g_write_fd{-1};  // lock-free: read inside the handler
struct sigaction g_old_int {
}, g_old_term{};

extern "C" void onSignal(int signal) {
  const int saved_errno = errno;
  const int fd = g_write_fd.load();
  if (fd >= 0) {
    const auto byte = static_cast<unsigned char>(signal);
    [[maybe_unused]] const ssize_t n = ::write(fd, &byte, 1);  // async-signal-safe
  }
  errno = saved_errno;
}

}  // namespace

std::string signalName(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal);
}

InterruptStop::InterruptStop(std::function<void(int signal)> on_signal)
    : on_signal_(std::move(on_signal)) {
  if (::pipe(pipe_) != 0) {
    error_ = std::string("cannot create the signal pipe: ") + std::strerror(errno);
    return;
  }
  ::fcntl(pipe_[1], F_SETFL, O_NONBLOCK);  // a full pipe never blocks the handler
  g_write_fd.store(pipe_[1]);
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // the stages' I/O goes on; cancellation ends them
  if (::sigaction(SIGINT, &action, &g_old_int) != 0 ||
      ::sigaction(SIGTERM, &action, &g_old_term) != 0) {
    error_ = std::string("cannot install the SIGINT / SIGTERM handlers: ") + std::strerror(errno);
  }
  thread_ = std::thread([this] { watch(); });
}

InterruptStop::~InterruptStop() {
  ::sigaction(SIGINT, &g_old_int, nullptr);
  ::sigaction(SIGTERM, &g_old_term, nullptr);
  g_write_fd.store(-1);
  if (thread_.joinable()) {
    const unsigned char quit = 0;
    [[maybe_unused]] const ssize_t n = ::write(pipe_[1], &quit, 1);
    thread_.join();
  }
  for (const int fd : pipe_) {
    if (fd >= 0) ::close(fd);
  }
}

void InterruptStop::watch() {
  for (;;) {
    unsigned char byte = 0;
    const ssize_t n = ::read(pipe_[0], &byte, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0 || byte == 0) return;  // the destructor's quit
    if (signal_.load(std::memory_order_acquire) != 0) {
      // a second signal while the first one's clean exit is under way: the channels are
      // already stopped, so the process may end at once, as the user insists
      ::signal(byte, SIG_DFL);
      ::raise(byte);
      continue;
    }
    received_at_ = Clock::now();
    signal_.store(byte, std::memory_order_release);
    if (on_signal_) on_signal_(byte);
    stopped_at_ = Clock::now();
    stopped_.store(true, std::memory_order_release);
  }
}

InterruptStop::Clock::time_point InterruptStop::stoppedAt() const {
  while (!stopped_.load(std::memory_order_acquire)) std::this_thread::yield();
  return stopped_at_;
}

}  // namespace fes::app
