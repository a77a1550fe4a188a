// ProgressRelay: a stage's thread posts progress without I/O, so a session loop is never
// held by a stderr that does not drain (devices/safety/progress_relay.h). stderr here is a
// pipe that is full and unread: the drawing thread blocks on it; the posting thread must
// not. And what the relay delivers, it delivers on its own thread of normal scheduling,
// after everything posted before a flush().
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <future>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "progress_bar.h"
#include "safety/progress_relay.h"
#include "safety/real_time_thread.h"

namespace {

using Clock = std::chrono::steady_clock;
using fes::devices::ProgressUpdate;
using BarRelay = fes::devices::ProgressRelay<ProgressUpdate>;

BarRelay::Deliver drawOn(fes::app::ProgressBar& bar) {
  return [&bar](const ProgressUpdate& u) { bar.update(u.fraction, u.detail, u.eta_s); };
}

// stderr replaced by a pipe filled to the brim; restored by the destructor
class FullStderrPipe {
 public:
  FullStderrPipe() {
    EXPECT_EQ(pipe(fds_), 0);
    std::fflush(stderr);
    saved_ = dup(STDERR_FILENO);
    dup2(fds_[1], STDERR_FILENO);
    const int flags = fcntl(STDERR_FILENO, F_GETFL);
    fcntl(STDERR_FILENO, F_SETFL, flags | O_NONBLOCK);
    const std::string junk(4096, 'x');
    while (write(STDERR_FILENO, junk.data(), junk.size()) > 0) filled_ += junk.size();
    fcntl(STDERR_FILENO, F_SETFL, flags);  // blocking again: the next write waits
  }
  ~FullStderrPipe() {
    std::fflush(stderr);
    dup2(saved_, STDERR_FILENO);
    close(saved_);
    close(fds_[0]);
    close(fds_[1]);
  }
  // reads what is in the pipe until `needle` was seen or `timeout` passed; returns all read
  std::string drainUntil(const std::string& needle, std::chrono::milliseconds timeout) {
    fcntl(fds_[0], F_SETFL, fcntl(fds_[0], F_GETFL) | O_NONBLOCK);
    std::string all;
    char buffer[8192];
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      const ssize_t n = read(fds_[0], buffer, sizeof buffer);
      if (n > 0) {
        all.append(buffer, static_cast<size_t>(n));
        if (all.find(needle) != std::string::npos) break;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    return all;
  }
  size_t filled() const { return filled_; }

 private:
  int fds_[2] = {-1, -1};
  int saved_ = -1;
  size_t filled_ = 0;
};

TEST(ProgressRelay, PostsNeverWaitForAStderrThatDoesNotDrain) {
  FullStderrPipe pipe;
  ASSERT_GT(pipe.filled(), 4096u) << "the pipe is full before the first draw";
  fes::app::ProgressBar bar("session 1");
  double worst_ms = 0.0;
  long posts = 0;
  {
    BarRelay relay(drawOn(bar));
    // a session loop: one post per 25-ms tick for 2 s, while the first draw is blocked
    auto loop = std::async(std::launch::async, [&] {
      for (int k = 0; k <= 80; ++k) {
        const std::string detail = "t " + std::to_string(k);
        const auto t0 = Clock::now();
        relay.postInPlace([&](ProgressUpdate& u) {
          u.fraction = k / 80.0;
          u.detail.assign(detail);
          u.eta_s = 1.0;
        });
        worst_ms = std::max(worst_ms,
                            std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        ++posts;
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
      }
    });
    const bool finished = loop.wait_for(std::chrono::seconds(20)) == std::future_status::ready;
    // unblock the drawing thread (whatever it drew), so the relay can be joined
    const std::string drawn = pipe.drainUntil("never printed", std::chrono::milliseconds(300));
    ASSERT_TRUE(finished) << "a post waited for the blocked stderr";
    EXPECT_NE(drawn.find("session 1 ["), std::string::npos) << "the blocked draw completes";
    EXPECT_EQ(relay.posted() + relay.skipped(), posts);
    EXPECT_GE(relay.posted(), posts - 5) << "the slot is busy only while a draw copies it";
  }
  std::printf("[ measured ] %ld posts while stderr was blocked, worst %.3f ms\n", posts, worst_ms);
  EXPECT_LT(worst_ms, 20.0) << "a post is a copy into a slot (microseconds)";
}

TEST(ProgressRelay, TheLastPostedProgressIsDrawn) {
  std::fflush(stderr);
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const int saved = dup(STDERR_FILENO);
  dup2(fds[1], STDERR_FILENO);
  {
    fes::app::ProgressBar bar("training");
    BarRelay relay(drawOn(bar));
    relay.post({0.5, "episode 20", 3.0});
  }
  std::fflush(stderr);
  dup2(saved, STDERR_FILENO);
  close(saved);
  close(fds[1]);
  std::string out;
  char buffer[1024];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) > 0;) {
    out.append(buffer, static_cast<size_t>(n));
  }
  close(fds[0]);
  EXPECT_NE(out.find("training [############............] episode 20  ETA 3 s"), std::string::npos)
      << out;
}

// The wizard's stage worker emits its Qt signals from the relay's thread: a SCHED_FIFO session
// loop posts ride samples, one thread of normal scheduling delivers them, newest first, and
// flush() returns once the newest was delivered (the worker's "finished" comes after).
TEST(ProgressRelay, ARealTimePosterIsDeliveredOnANormalThreadAndFlushWaitsForIt) {
  struct RideSample {
    int k = -1;
  };
  std::mutex m;
  std::vector<int> delivered;
  std::set<std::thread::id> deliverers;
  int fifo_deliveries = 0;
  fes::devices::ProgressRelay<RideSample> relay([&](const RideSample& s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // a slow hand-off to a GUI
    const std::lock_guard lock(m);
    delivered.push_back(s.k);
    deliverers.insert(std::this_thread::get_id());
    if (sched_getscheduler(0) == SCHED_FIFO) ++fifo_deliveries;
  });
  std::thread::id poster;
  std::string poster_scheduling;
  constexpr int kPosts = 200;
  long accepted = 0;
  std::thread([&] {
    const fes::devices::RealTimeThreadScope real_time(fes::devices::kSessionLoopPriority);
    poster = std::this_thread::get_id();
    poster_scheduling = real_time.description();
    for (int k = 0; k < kPosts; ++k) {
      if (relay.post({k})) ++accepted;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }).join();
  // the last word from a normal thread: retried until the slot takes it, then flushed
  while (!relay.post({kPosts})) std::this_thread::yield();
  relay.flush();
  const std::lock_guard lock(m);
  std::printf("[ measured ] poster %s: %ld posted, %ld skipped, %zu delivered\n",
              poster_scheduling.c_str(), relay.posted(), relay.skipped(), delivered.size());
  ASSERT_FALSE(delivered.empty());
  EXPECT_EQ(delivered.back(), kPosts) << "flush() returned before the newest was delivered";
  EXPECT_TRUE(std::is_sorted(delivered.begin(), delivered.end())) << "never an older one after";
  EXPECT_EQ(relay.posted(), accepted + 1);
  EXPECT_LE(static_cast<long>(delivered.size()), relay.posted()) << "one delivery per post at most";
  ASSERT_EQ(deliverers.size(), 1u);
  EXPECT_NE(*deliverers.begin(), poster);
  EXPECT_NE(*deliverers.begin(), std::this_thread::get_id());
  EXPECT_EQ(fifo_deliveries, 0) << "a delivery ran SCHED_FIFO";
}

// A relay with a min_interval (the wizard's: 20 ms) bounds how often a poster as fast as
// the CPU is delivered, whatever the delivery costs: at most one delivery per interval,
// always the newest, and flush() delivers the one pending at once instead of waiting out
// the interval. The same poster on an unpaced relay, for comparison.
TEST(ProgressRelay, APacedRelayDeliversAtMostOncePerIntervalAndFlushesTheNewest) {
  struct Post {
    long k = -1;
  };
  constexpr auto kInterval = std::chrono::milliseconds(20);
  constexpr auto kPosting = std::chrono::milliseconds(200);
  struct Delivery {
    long k;
    Clock::time_point at;
  };
  const auto ride = [&](Clock::duration interval, std::vector<Delivery>* deliveries,
                        long* last_posted, double* flush_ms) {
    std::mutex m;
    fes::devices::ProgressRelay<Post> relay(
        [&](const Post& p) {
          const std::lock_guard lock(m);
          deliveries->push_back({p.k, Clock::now()});
        },
        interval);
    long k = 0;
    for (const auto end = Clock::now() + kPosting; Clock::now() < end;) relay.post({k++});
    while (!relay.post({k})) std::this_thread::yield();  // the last word, taken
    *last_posted = k;
    const auto t0 = Clock::now();
    relay.flush();
    *flush_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const std::lock_guard lock(m);
    return relay.posted();
  };
  std::vector<Delivery> paced, unpaced;
  long last = 0, unpaced_last = 0;
  double flush_ms = 0.0, unpaced_flush_ms = 0.0;
  const long posted = ride(kInterval, &paced, &last, &flush_ms);
  const long unpaced_posted = ride({}, &unpaced, &unpaced_last, &unpaced_flush_ms);
  std::printf(
      "[ measured ] %ld posts in 200 ms: %zu deliveries paced at 20 ms (flush %.2f ms), "
      "%zu of %ld unpaced\n",
      posted, paced.size(), flush_ms, unpaced.size(), unpaced_posted);
  ASSERT_GE(paced.size(), 2u);
  EXPECT_EQ(paced.back().k, last) << "flush() returned before the newest was delivered";
  EXPECT_EQ(unpaced.back().k, unpaced_last);
  // every delivery but the flushed last one waited out the interval after the one before
  for (std::size_t i = 1; i + 1 < paced.size(); ++i) {
    EXPECT_GE(paced[i].at - paced[i - 1].at, kInterval) << i;
    EXPECT_GT(paced[i].k, paced[i - 1].k) << "the newest, never an older one";
  }
  const auto span = paced.back().at - paced.front().at;
  EXPECT_LE(static_cast<long>(paced.size()), span / kInterval + 2);
}

}  // namespace
