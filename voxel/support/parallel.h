#pragma once
// Deterministic parallel loops. Work item i always runs exactly once and writes only its own output
// slot, so results never depend on the thread count or on scheduling. Threads are plain std::thread
// (no global pool): callers pass the thread count explicitly; 1 means "run inline".

#include <algorithm>
#include <atomic>
#include <chrono>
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
///
/// Inside RunOnWorkers, a worker that runs out of items lends itself to the others: a Run called from
/// within a body (an evaluation's brick loop) is shared with the workers that are idle at that moment,
/// or runs inline when none is. So the last poses of a batch do not leave a worker waiting. Results
/// stay independent of who runs what: items write only their own slots.
///
/// Hand-offs are the cost of such short loops: a helper that has finished waits for the next Run by
/// spinning for up to kSpin before it blocks on a condition variable, and the owner waits for the
/// helpers the same way, so that back-to-back Runs (the overlap evaluations of one V0 search) pass
/// without a sleep and a wake-up each.
class WorkerTeam {
 public:
  explicit WorkerTeam(int size) {
    for (int w = 1; w < std::max(1, size); ++w) helpers_.emplace_back([this, w] { HelperLoop(w); });
  }
  ~WorkerTeam() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_.store(true);
    }
    wake_.notify_all();
    for (std::thread& t : helpers_) t.join();
  }
  WorkerTeam(const WorkerTeam&) = delete;
  WorkerTeam& operator=(const WorkerTeam&) = delete;

  int size() const { return static_cast<int>(helpers_.size()) + 1; }

  void Run(int64_t n, const std::function<void(int64_t)>& body) {
    if (in_job_.load(std::memory_order_acquire)) {  // from inside a RunOnWorkers body
      Share(n, body);
      return;
    }
    RunOnWorkers(n, [&body](int, int64_t i) { body(i); });
  }

  /// As Run, with body(worker, i): worker in [0, size()) names the thread (0: the caller), so that
  /// body may use state owned by that worker (ParallelFor's contract, without starting threads).
  void RunOnWorkers(int64_t n, const std::function<void(int, int64_t)>& body) {
    if (helpers_.empty() || n <= 1) {
      for (int64_t i = 0; i < n; ++i) body(0, i);
      return;
    }
    body_ = &body;
    n_ = n;
    next_.store(0, std::memory_order_relaxed);
    busy_.store(static_cast<int>(helpers_.size()), std::memory_order_relaxed);
    working_.store(size());
    in_job_.store(true, std::memory_order_release);
    {
      // Under the lock, so that a helper about to block sees the new generation or gets the notify.
      std::lock_guard<std::mutex> lock(mutex_);
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    Work(body, 0, n);
    LendUntilAllDone();
    in_job_.store(false, std::memory_order_release);
    if (!SpinUntil([this] { return busy_.load(std::memory_order_acquire) == 0; })) {
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [this] { return busy_.load(std::memory_order_acquire) == 0; });
    }
    body_ = nullptr;
  }

 private:
  static constexpr std::chrono::microseconds kSpin{50};

  // One turn of a spin loop: the CPU's pause hint where it has one.
  static void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }

  // Spins (with a pause) until done() or kSpin has passed; true when done().
  template <class Done>
  static bool SpinUntil(Done done) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0;; ++i) {
      if (done()) return true;
      CpuRelax();
      if ((i & 63) == 63 && std::chrono::steady_clock::now() - start > kSpin) return done();
    }
  }
  void Work(const std::function<void(int, int64_t)>& body, int worker, int64_t n) {
    for (int64_t i = next_.fetch_add(1); i < n; i = next_.fetch_add(1)) body(worker, i);
  }
  // A worker out of items: it joins the shared Runs that the others post until none works any more.
  // A shared Run is active while share_generation_ is odd; a joiner counts itself in share_joined_
  // before it checks the generation again, and the poster closes the generation before it waits for
  // share_joined_ to fall to 0 (sequentially consistent on both sides), so no joiner works on a
  // closed Run, and the poster returns only when every joiner has left it.
  void LendUntilAllDone() {
    working_.fetch_sub(1);
    idle_.fetch_add(1);
    uint64_t last = 0;
    for (int i = 0; working_.load() > 0; ++i) {
      const uint64_t g = share_generation_.load();
      if ((g & 1) && g != last) {
        share_joined_.fetch_add(1);
        if (share_generation_.load() == g) {
          const std::function<void(int64_t)>& body = *share_body_;
          const int64_t n = share_n_;
          for (int64_t j = share_next_.fetch_add(1); j < n; j = share_next_.fetch_add(1)) body(j);
        }
        share_joined_.fetch_sub(1);
        last = g;
        continue;
      }
      CpuRelax();
      if ((i & 1023) == 1023) std::this_thread::yield();
    }
    idle_.fetch_sub(1);
  }
  // A Run from inside a body: shared with the idle workers, or inline when there are none (or another
  // worker's Run holds the one slot).
  void Share(int64_t n, const std::function<void(int64_t)>& body) {
    bool expected = false;
    if (n <= 1 || idle_.load() == 0 || !share_claimed_.compare_exchange_strong(expected, true)) {
      for (int64_t i = 0; i < n; ++i) body(i);
      return;
    }
    share_body_ = &body;
    share_n_ = n;
    share_next_.store(0);
    share_generation_.fetch_add(1);  // odd: open
    for (int64_t j = share_next_.fetch_add(1); j < n; j = share_next_.fetch_add(1)) body(j);
    share_generation_.fetch_add(1);  // even: closed
    while (share_joined_.load() > 0) {
      CpuRelax();
    }
    share_claimed_.store(false);
  }
  void HelperLoop(int worker) {
    uint64_t seen = 0;
    for (;;) {
      const auto fresh = [&] { return stop_.load(std::memory_order_acquire) || generation_.load(std::memory_order_acquire) != seen; };
      if (!SpinUntil(fresh)) {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, fresh);
      }
      if (stop_.load(std::memory_order_acquire)) return;
      seen = generation_.load(std::memory_order_acquire);
      Work(*body_, worker, n_);
      LendUntilAllDone();
      if (busy_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        std::lock_guard<std::mutex> lock(mutex_);  // the owner may be between its check and its wait
        done_.notify_one();
      }
    }
  }

  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  // Written by the owner before generation_ is bumped (release), read by the helpers after they see
  // it (acquire).
  const std::function<void(int, int64_t)>* body_ = nullptr;
  int64_t n_ = 0;
  std::atomic<int64_t> next_{0};
  std::atomic<int> busy_{0};
  std::atomic<uint64_t> generation_{0};
  std::atomic<bool> stop_{false};
  // The job's lending (LendUntilAllDone, Share).
  std::atomic<bool> in_job_{false};
  std::atomic<int> working_{0}, idle_{0};
  std::atomic<bool> share_claimed_{false};
  std::atomic<uint64_t> share_generation_{0};
  std::atomic<int> share_joined_{0};
  std::atomic<int64_t> share_next_{0};
  const std::function<void(int64_t)>* share_body_ = nullptr;
  int64_t share_n_ = 0;
};

}  // namespace jointsynth
