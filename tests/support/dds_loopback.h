#pragma once
// The controller side of the two-process DDS tests (a program of app/ as a child, the test
// on the bus): the bus options on the shipped loopback profile (needs FES_RESOURCES_DIR),
// waiting for a condition against a deadline, and the milliseconds between two instants
// (the latencies the tests print).
#include <chrono>
#include <string>
#include <thread>

#include "dds/dds_options.h"

namespace fes::testing {

// DDS domain `domain` (one of dds_domains.h), UDP on 127.0.0.1 only
inline devices::DdsOptions loopbackDdsOptions(int domain) {
  devices::DdsOptions o;
  o.domain = domain;
  o.profile_path = std::string(FES_RESOURCES_DIR) + "/dds/loopback.xml";
  return o;
}

// polls `done` every `poll` until it is true (true) or `timeout` has passed (false)
template <typename Done>
bool waitFor(Done&& done, std::chrono::milliseconds timeout,
             std::chrono::milliseconds poll = std::chrono::milliseconds{1}) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(poll);
  }
  return true;
}

inline double msBetween(std::chrono::steady_clock::time_point a,
                        std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace fes::testing
