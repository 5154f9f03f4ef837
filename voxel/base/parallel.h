#pragma once
// Deterministic parallel loops. Work item i always runs exactly once and writes only its own output
// slot, so results never depend on the thread count or on scheduling. Threads are plain std::thread
// (no global pool): callers pass the thread count explicitly; 1 means "run inline".

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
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

/// A fixed team of helper threads for fine-grained loops inside one evaluation (a few hundred µs of
/// work, too short to pay for starting threads each time). Run(n, body) calls body(i) for every i in
/// [0, n) on the caller and the helpers, each i exactly once, and returns when all are done; like
/// ParallelFor, body must write only state owned by item i. A team of size 1 runs inline. Not
/// reentrant: one Run at a time, from one thread (the team's owner).
class WorkerTeam {
 public:
  explicit WorkerTeam(int size) {
    for (int w = 1; w < std::max(1, size); ++w) helpers_.emplace_back([this, w] { HelperLoop(w); });
  }
  ~WorkerTeam() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : helpers_) t.join();
  }
  WorkerTeam(const WorkerTeam&) = delete;
  WorkerTeam& operator=(const WorkerTeam&) = delete;

  int size() const { return static_cast<int>(helpers_.size()) + 1; }

  void Run(int64_t n, const std::function<void(int64_t)>& body) {
    RunOnWorkers(n, [&body](int, int64_t i) { body(i); });
  }

  /// As Run, with body(worker, i): worker in [0, size()) names the thread (0: the caller), so that
  /// body may use state owned by that worker (ParallelFor's contract, without starting threads).
  void RunOnWorkers(int64_t n, const std::function<void(int, int64_t)>& body) {
    if (helpers_.empty() || n <= 1) {
      for (int64_t i = 0; i < n; ++i) body(0, i);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      body_ = &body;
      n_ = n;
      next_.store(0);
      busy_ = static_cast<int>(helpers_.size());
      ++generation_;
    }
    wake_.notify_all();
    Work(body, 0, n);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return busy_ == 0; });
    body_ = nullptr;
  }

 private:
  void Work(const std::function<void(int, int64_t)>& body, int worker, int64_t n) {
    for (int64_t i = next_.fetch_add(1); i < n; i = next_.fetch_add(1)) body(worker, i);
  }
  void HelperLoop(int worker) {
    uint64_t seen = 0;
    for (;;) {
      const std::function<void(int, int64_t)>* body;
      int64_t n;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        body = body_;
        n = n_;
      }
      Work(*body, worker, n);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (--busy_ == 0) done_.notify_one();
      }
    }
  }

  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int, int64_t)>* body_ = nullptr;
  int64_t n_ = 0;
  std::atomic<int64_t> next_{0};
  int busy_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
};

}  // namespace jointsynth
