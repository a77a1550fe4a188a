#pragma once
// A fake Hasomed RehaStim1 on the master side of a pseudo-terminal, for the tests of the
// serial driver and the stim bridge: its thread parses every packet with the ScienceMode1
// decoder, checks it against the protocol (an update only after an init, with the init's
// channel count and CCL timing), records it with its arrival time, and answers an
// acknowledgement per packet: OK, an error, late, or not at all, per command kind.
// Anything it finds wrong is answered with an error and listed in violations().
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "rehastim/rehastim_stimulator.h"
#include "rehastim/sciencemode1_codec.h"

namespace fes::testing {

namespace sm = fes::devices::sciencemode1;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

inline double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// What the fake answers to packets of one kind.
enum class Answer { ok, error, late, none };

struct Received {
  sm::ParsedFrame frame;
  Clock::time_point at;
};

class FakeRehaStim {
 public:
  FakeRehaStim() {
    char name[128] = {};
    if (openpty(&master_, &slave_, name, nullptr, nullptr) != 0) {
      ADD_FAILURE() << "openpty failed";
      return;
    }
    slave_path_ = name;
    termios tio{};
    tcgetattr(slave_, &tio);
    cfmakeraw(&tio);  // no echo before the driver sets the port up itself
    tcsetattr(slave_, TCSANOW, &tio);
    fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
    for (auto& a : answers_) a = Answer::ok;
    thread_ = std::thread([this] { run(); });
  }
  ~FakeRehaStim() {
    quit_ = true;
    if (thread_.joinable()) thread_.join();
    if (slave_ >= 0) close(slave_);
    if (master_ >= 0) close(master_);
  }

  const std::string& slavePath() const { return slave_path_; }
  void answer(sm::CommandKind kind, Answer how) { answers_[static_cast<size_t>(kind)] = how; }
  void lateBy(std::chrono::milliseconds delay) { late_ms_ = static_cast<int>(delay.count()); }
  std::vector<Received> received() const {
    const std::lock_guard lock(mutex_);
    return received_;
  }
  std::vector<std::string> violations() const {
    const std::lock_guard lock(mutex_);
    return violations_;
  }
  size_t count() const {
    const std::lock_guard lock(mutex_);
    return received_.size();
  }
  void clear() {
    const std::lock_guard lock(mutex_);
    received_.clear();
  }
  // Waits until at least n packets arrived; false after `timeout`.
  bool waitFor(size_t n, std::chrono::milliseconds timeout) const {
    const auto until = Clock::now() + timeout;
    while (Clock::now() < until) {
      if (count() >= n) return true;
      std::this_thread::sleep_for(200us);
    }
    return count() >= n;
  }
  bool stimulating() const { return initialised_; }

 private:
  void run() {
    std::vector<sm::ParsedFrame> frames;
    uint8_t buffer[256];
    while (!quit_) {
      pollfd pfd{master_, POLLIN, 0};
      if (poll(&pfd, 1, 10) <= 0) continue;
      const ssize_t n = read(master_, buffer, sizeof buffer);
      if (n <= 0) continue;
      const auto at = Clock::now();
      frames.clear();
      parser_.feed(std::span<const uint8_t>(buffer, static_cast<size_t>(n)), frames);
      for (auto& f : frames) handle(f, at);
    }
  }

  // The device's side of the protocol: what it would accept.
  void handle(sm::ParsedFrame& frame, Clock::time_point at) {
    std::string problem = frame.error;
    if (frame.command) {
      if (const auto* init = std::get_if<sm::InitFields>(&*frame.command)) {
        init_ = *init;
        initialised_ = true;
      } else if (const auto* update = std::get_if<sm::UpdateFields>(&*frame.command)) {
        problem = initialised_ ? sm::validateUpdateForInit(*update, init_)
                               : "update while not initialised";
      } else if (std::holds_alternative<sm::StopFields>(*frame.command)) {
        initialised_ = false;
      }
    }
    const Answer how = answers_[static_cast<size_t>(frame.kind)];
    {
      const std::lock_guard lock(mutex_);
      if (!problem.empty()) violations_.push_back(problem);
      received_.push_back({frame, at});
    }
    if (how == Answer::none) return;
    if (how == Answer::late)
      std::this_thread::sleep_for(std::chrono::milliseconds(late_ms_.load()));
    const uint8_t ack =
        sm::encodeAcknowledgement(frame.kind, how != Answer::error && problem.empty());
    (void)!write(master_, &ack, 1);
  }

  int master_ = -1;
  int slave_ = -1;  // kept open: the master never sees a hang-up between driver opens
  std::string slave_path_;
  std::thread thread_;
  std::atomic<bool> quit_{false};
  std::array<std::atomic<Answer>, 4> answers_;
  std::atomic<int> late_ms_{100};
  sm::FrameParser parser_;
  sm::InitFields init_;
  std::atomic<bool> initialised_{false};
  mutable std::mutex mutex_;
  std::vector<Received> received_;
  std::vector<std::string> violations_;
};

// The serial driver's configuration for the fake's port (its defaults otherwise): what the
// driver's and the bridge core's tests open.
inline devices::RehaStimConfig configFor(const FakeRehaStim& fake) {
  devices::RehaStimConfig config;
  config.port_path = fake.slavePath();
  return config;
}

}  // namespace fes::testing
