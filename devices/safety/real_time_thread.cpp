#include "safety/real_time_thread.h"

#include <pthread.h>
#include <sched.h>

#include <cstring>

namespace fes::devices {

namespace {

std::string raise(int priority, bool* ok) {
  sched_param param{};
  param.sched_priority = priority;
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  *ok = error == 0;
  if (*ok) return "SCHED_FIFO " + std::to_string(priority);
  return std::string("normal scheduling: ") + std::strerror(error);
}

}  // namespace

RealTimeThreadScope::RealTimeThreadScope(int priority) {
  sched_param old{};
  if (pthread_getschedparam(pthread_self(), &old_policy_, &old) != 0) {
    description_ = "normal scheduling: the thread's policy is unreadable";
    return;
  }
  old_priority_ = old.sched_priority;
  description_ = raise(priority, &active_);
}

RealTimeThreadScope::~RealTimeThreadScope() {
  if (!active_) return;
  sched_param old{};
  old.sched_priority = old_priority_;
  pthread_setschedparam(pthread_self(), old_policy_, &old);
}

std::string makeThreadRealTime(int priority) {
  bool ok = false;
  return raise(priority, &ok);
}

}  // namespace fes::devices
