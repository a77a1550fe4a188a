#pragma once
// Runs task(i) for i in [0, count) on up to `threads` threads, the calling thread being
// one of them. Callers write each result into its own slot and combine the slots in
// index order afterwards, so what they compute never depends on the thread count. The
// first exception a task throws is rethrown on the calling thread after all have joined.
#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace fes {

template <class Task>
void runParallel(int count, int threads, const Task& task) {
  const int workers = std::max(1, std::min(threads, count));
  std::atomic<int> next{0};
  std::vector<std::exception_ptr> errors(static_cast<size_t>(workers));
  auto work = [&](int worker) {
    try {
      for (int i = next++; i < count; i = next++) task(i);
    } catch (...) {
      errors[static_cast<size_t>(worker)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(workers - 1));
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace fes
