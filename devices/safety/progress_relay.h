#pragma once
// Progress from a real-time thread to whoever shows it, without I/O or a wait on that
// thread. A session loop runs SCHED_FIFO (real_time_thread.h). A write to stderr can block
// it (a pipe the reader has not drained, a file held by the journal or dirty-page
// throttling) past the 100-ms lapse rule: a false safety stop (seen at load ~10, a
// "controller lapse" mid-session of `fescycle --headless`). A Qt signal queued to the GUI
// allocates an event and takes the receiving thread's event-queue lock, which a busy GUI
// thread holds. post() never blocks: it copies the newest update into one slot and wakes a
// normal-priority thread, which delivers it (draws the bar, emits the signal).
//
// Coalescing alone does not bound the rate: a delivery that only queues a Qt signal returns
// in microseconds, so a poster as fast as the CPU (the virtual cyclist, fine-tuning steps)
// is delivered nearly one to one, and each queued signal waits in the GUI's event queue.
// With a min_interval the thread delivers at most once per interval, always the newest;
// flush() and the destructor deliver what is pending at once, so a last update (100 %, the
// session's last sample) is never held back or lost.
//
// Qt-free and header-only, so that app/ (the headless progress bar) and ui/ (the wizard's
// stage worker) both use it.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

namespace fes::devices {

// A stage's progress as a progress bar or a page shows it.
struct ProgressUpdate {
  double fraction = 0.0;  // [0, 1]
  std::string detail;
  double eta_s = -1.0;  // < 0: no estimate
};

template <class Update>
class ProgressRelay {
 public:
  using Deliver = std::function<void(const Update&)>;

  // Starts the delivering thread, which inherits the caller's scheduling: construct the
  // relay outside any real-time scope. min_interval: the least time between two deliveries
  // (zero: as fast as the delivering thread goes).
  explicit ProgressRelay(Deliver deliver, std::chrono::steady_clock::duration min_interval = {})
      : deliver_(std::move(deliver)), min_interval_(min_interval), thread_([this] { run(); }) {}
  ~ProgressRelay() {  // delivers the last update pending, then joins
    {
      const std::lock_guard lock(mutex_);
      quit_ = true;
    }
    wake_.notify_one();
    paced_.notify_one();
    thread_.join();
  }
  ProgressRelay(const ProgressRelay&) = delete;
  ProgressRelay& operator=(const ProgressRelay&) = delete;

  // Non-blocking: when the delivering thread holds the slot (while it copies it out), this
  // update is skipped and false returned; the next one carries newer news.
  bool post(const Update& update) {
    return postInPlace([&update](Update& slot) { slot = update; });
  }
  // As post(), with `write(Update& slot)` filling the slot: a string assigned into it keeps
  // the slot's capacity, so nothing is allocated once warm (no temporary Update either).
  template <class Write>
  bool postInPlace(Write&& write) {
    std::unique_lock lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) {
      skipped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    write(slot_);
    pending_ = true;
    posted_.fetch_add(1, std::memory_order_relaxed);
    lock.unlock();
    wake_.notify_one();
    return true;
  }

  // Delivers the update pending (if any) now, without waiting out min_interval, and waits
  // until it has been delivered, so that what the caller does next (a "finished" signal)
  // comes after it. Never on a real-time thread.
  void flush() {
    std::unique_lock lock(mutex_);
    ++flushing_;
    paced_.notify_one();
    delivered_.wait(lock, [this] { return !pending_ && !delivering_; });
    --flushing_;
  }

  // Updates posted and skipped (a busy slot), for the tests.
  long posted() const { return posted_.load(std::memory_order_relaxed); }
  long skipped() const { return skipped_.load(std::memory_order_relaxed); }

 private:
  void run() {
    Update update{};
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return pending_ || quit_; });
      if (!pending_) return;  // quit with nothing left to deliver
      // the rest of the interval since the last delivery; posts meanwhile replace the slot
      if (min_interval_ > std::chrono::steady_clock::duration::zero()) {
        paced_.wait_until(lock, last_delivery_ + min_interval_,
                          [this] { return quit_ || flushing_ > 0; });
      }
      update = slot_;
      pending_ = false;
      delivering_ = true;
      lock.unlock();
      deliver_(update);  // the I/O or the signal, on this thread only
      lock.lock();
      last_delivery_ = std::chrono::steady_clock::now();
      delivering_ = false;
      delivered_.notify_all();
    }
  }

  Deliver deliver_;
  const std::chrono::steady_clock::duration min_interval_;
  std::chrono::steady_clock::time_point last_delivery_{};  // under mutex_
  int flushing_ = 0;                                       // flush() calls waiting: deliver at once
  std::mutex mutex_;
  // wake_: a post or quit; paced_: the interval's wait, cut short only by a flush or quit
  // (posts do not wake it: the poster's try_lock then rarely meets this thread)
  std::condition_variable wake_, paced_, delivered_;
  bool quit_ = false;
  bool pending_ = false;
  bool delivering_ = false;
  Update slot_{};
  std::atomic<long> posted_{0}, skipped_{0};
  std::thread thread_;  // last: starts once everything above exists
};

}  // namespace fes::devices
