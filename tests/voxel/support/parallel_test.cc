// Tests voxel/support/parallel.h: ParallelFor and WorkerTeam run every item exactly once, whatever the
// thread count, and a Run from inside a RunOnWorkers body (a worker's brick loop while others are
// idle) is shared or run inline, every nested item still exactly once, with the same sums as a serial
// loop. Repeated many times, so that a lost hand-off or a double run would show.
#include "voxel/support/parallel.h"

#include <atomic>
#include <cstdint>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

namespace jointsynth {
namespace {

TEST(ParallelFor, RunsEveryItemOnceOnItsWorkers) {
  for (int threads : {1, 2, 3, 8}) {
    std::vector<std::atomic<int>> runs(1000);
    std::vector<int> worker_of(1000, -1);
    ParallelFor(1000, threads, [&](int worker, int64_t i) {
      ++runs[i];
      worker_of[i] = worker;
    });
    for (size_t i = 0; i < runs.size(); ++i) {
      ASSERT_EQ(runs[i].load(), 1) << i;
      ASSERT_GE(worker_of[i], 0);
      ASSERT_LT(worker_of[i], threads);
    }
  }
}

TEST(WorkerTeam, RunsEveryItemOnceAcrossManyBackToBackRuns) {
  for (int size : {1, 2, 3}) {
    WorkerTeam team(size);
    ASSERT_EQ(team.size(), size);
    for (int repeat = 0; repeat < 2000; ++repeat) {
      const int64_t n = 1 + repeat % 37;
      std::vector<std::atomic<int>> runs(static_cast<size_t>(n));
      team.Run(n, [&](int64_t i) { ++runs[i]; });
      for (int64_t i = 0; i < n; ++i) ASSERT_EQ(runs[i].load(), 1) << "size " << size << " run " << repeat << " item " << i;
    }
  }
}

// Each outer item (a "pose") sums its own nested items (its "bricks") through team.Run, as an
// evaluation does inside EvaluatorPool::Evaluate; the outer items have very different sizes, so
// that workers run out of items while others still work and lend themselves.
TEST(WorkerTeam, NestedRunsInsideAJobRunEveryItemOnceAndSumAsASerialLoop) {
  for (int size : {2, 3}) {
    WorkerTeam team(size);
    for (int repeat = 0; repeat < 300; ++repeat) {
      const int64_t outer = 2 + repeat % 7;
      std::vector<double> sums(static_cast<size_t>(outer), 0.0), expected(static_cast<size_t>(outer), 0.0);
      std::vector<int> owner(static_cast<size_t>(outer), -1);
      std::atomic<int64_t> nested_runs{0};
      team.RunOnWorkers(outer, [&](int worker, int64_t o) {
        owner[o] = worker;
        const int64_t n = 10 + (o * 37 + repeat) % 400;
        std::vector<double> parts(static_cast<size_t>(n), 0.0);
        std::vector<std::atomic<int>> runs(static_cast<size_t>(n));
        team.Run(n, [&](int64_t i) {
          ++runs[i];
          ++nested_runs;
          double v = 0;
          for (int k = 0; k < 50; ++k) v += 1.0 / (1.0 + i + k + o);
          parts[i] = v;
        });
        for (int64_t i = 0; i < n; ++i) ASSERT_EQ(runs[i].load(), 1) << "pose " << o << " brick " << i;
        sums[o] = std::accumulate(parts.begin(), parts.end(), 0.0);  // in brick order
      });
      int64_t total = 0;
      for (int64_t o = 0; o < outer; ++o) {
        const int64_t n = 10 + (o * 37 + repeat) % 400;
        total += n;
        double s = 0;
        for (int64_t i = 0; i < n; ++i) {
          double v = 0;
          for (int k = 0; k < 50; ++k) v += 1.0 / (1.0 + i + k + o);
          s += v;
        }
        expected[o] = s;
        ASSERT_GE(owner[o], 0);
        ASSERT_LT(owner[o], size);
      }
      EXPECT_EQ(nested_runs.load(), total);
      EXPECT_EQ(sums, expected) << "repeat " << repeat;  // bitwise: the same sums whoever ran the items
    }
  }
}

}  // namespace
}  // namespace jointsynth
