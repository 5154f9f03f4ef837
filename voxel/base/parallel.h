#pragma once
// Deterministic parallel loops. Work item i always runs exactly once and writes only its own output
// slot, so results never depend on the thread count or on scheduling. Threads are plain std::thread
// (no global pool): callers pass the thread count explicitly; 1 means "run inline".

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace jointsynth {

/// The default thread count: the hardware concurrency, at least 1.
inline int DefaultThreadCount() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Calls body(worker, i) for every i in [0, n), on up to `threads` workers (worker in [0, threads)).
/// Items are handed out dynamically; `body` must write only state owned by item i or by `worker`.
template <class Body>
void ParallelFor(int64_t n, int threads, Body&& body) {
  threads = static_cast<int>(std::clamp<int64_t>(threads, 1, std::max<int64_t>(1, n)));
  if (threads == 1) {
    for (int64_t i = 0; i < n; ++i) body(0, i);
    return;
  }
  std::atomic<int64_t> next{0};
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  auto run = [&](int worker) {
    for (int64_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) body(worker, i);
  };
  for (int w = 1; w < threads; ++w) pool.emplace_back(run, w);
  run(0);
  for (std::thread& t : pool) t.join();
}

}  // namespace jointsynth
