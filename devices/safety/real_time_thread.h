#pragma once
// Real-time scheduling for the threads that keep stimulation safe on real devices (the
// session loop, the lapse watchdog, the bike-sim's physics, the stim bridge's update
// loop). A 100-ms lapse rule and a 50-ms crank deadline are only as good as the
// scheduler: on a busy machine a normal thread can wait longer than that for a core and
// trip a false safety stop (measured: a `controller lapse` stop in one of ten sessions at
// load 13 on a 2-core box). SCHED_FIFO threads run before every normal thread. They only
// ever wait on timers or the bus between short steps, so they cannot starve the machine.
// Without the privilege (not root, no CAP_SYS_NICE, no RT budget in the cgroup) the
// thread stays as it was and `active()` says so; callers report it once.
#include <string>

namespace fes::devices {

// Priorities within SCHED_FIFO (1..99): the watchdog above the loops it watches.
inline constexpr int kSessionLoopPriority = 40;
// Fast DDS's own threads (receive, events, discovery), which deliver the crank stream and
// the commands: created inside a scope at this priority, so they inherit it.
inline constexpr int kBusThreadPriority = 35;
inline constexpr int kWatchdogPriority = 45;

// For the scope's lifetime the calling thread runs SCHED_FIFO at `priority`; the old
// policy and priority come back at the end. Threads created inside the scope inherit
// SCHED_FIFO, so do not start CPU-bound work (training) inside one.
class RealTimeThreadScope {
 public:
  explicit RealTimeThreadScope(int priority);
  ~RealTimeThreadScope();
  RealTimeThreadScope(const RealTimeThreadScope&) = delete;
  RealTimeThreadScope& operator=(const RealTimeThreadScope&) = delete;

  bool active() const { return active_; }
  // "SCHED_FIFO 40" or why not ("normal scheduling: Operation not permitted").
  const std::string& description() const { return description_; }

 private:
  bool active_ = false;
  int old_policy_ = 0;
  int old_priority_ = 0;
  std::string description_;
};

// Makes the calling thread SCHED_FIFO at `priority` for the rest of its life (a thread
// that exists only to keep time); returns the same description as the scope.
std::string makeThreadRealTime(int priority);

}  // namespace fes::devices
