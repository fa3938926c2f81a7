// The thread pool that the web build's loops and task groups run on, built and run natively:
// every chunk once, on several threads at once, exceptions carried to the caller, a loop inside
// a loop inline, tasks on the pool's threads; and the facade (util/parallel.h) over it, as the
// WebAssembly build compiles it.

#define BOLDRAY_PARALLEL_POOL 1  // this file only: the facade over the pool, not oneTBB
#include "boldray/util/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <latch>
#include <numeric>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace boldray {
namespace {

TEST(ThreadPool, RunsEveryChunkOnceOnAllItsThreadsTogether) {
  ThreadPool pool(3);
  EXPECT_EQ(pool.concurrency(), 4);
  std::vector<std::atomic<int>> runs(1000);
  std::latch together(4);  // the first four chunks wait for each other: four threads at once
  std::mutex idsMutex;
  std::set<std::thread::id> ids;
  pool.runChunks(1000, [&](std::int64_t i) {
    if (i < 4) {
      together.arrive_and_wait();
      const std::lock_guard lock(idsMutex);
      ids.insert(std::this_thread::get_id());
    }
    runs[static_cast<std::size_t>(i)].fetch_add(1);
  });
  for (const auto& r : runs) ASSERT_EQ(r.load(), 1);
  EXPECT_EQ(ids.size(), 4u);
  EXPECT_TRUE(ids.count(std::this_thread::get_id()));  // the caller works too
}

TEST(ThreadPool, AChunksExceptionReachesTheCallerAfterTheOthersRan) {
  ThreadPool pool(2);
  std::atomic<int> ran{0};
  EXPECT_THROW(pool.runChunks(100,
                              [&](std::int64_t i) {
                                ran.fetch_add(1);
                                if (i == 17) throw std::runtime_error("chunk 17");
                              }),
               std::runtime_error);
  EXPECT_EQ(ran.load(), 100);
  pool.runChunks(5, [&](std::int64_t) { ran.fetch_add(1); });  // the pool still works
  EXPECT_EQ(ran.load(), 105);
}

TEST(ThreadPool, ALoopInsideAChunkRunsInlineOnItsThread) {
  ThreadPool pool(2);
  std::atomic<int> inner{0}, elsewhere{0};
  pool.runChunks(8, [&](std::int64_t) {
    const auto outer = std::this_thread::get_id();
    pool.runChunks(10, [&](std::int64_t) {
      inner.fetch_add(1);
      if (std::this_thread::get_id() != outer) elsewhere.fetch_add(1);
    });
  });
  EXPECT_EQ(inner.load(), 80);
  EXPECT_EQ(elsewhere.load(), 0);
}

TEST(ThreadPool, WithoutThreadsEverythingRunsOnTheCaller) {
  ThreadPool pool(0);
  EXPECT_EQ(pool.concurrency(), 1);
  const auto caller = std::this_thread::get_id();
  int n = 0;
  pool.runChunks(10, [&](std::int64_t) { n += std::this_thread::get_id() == caller; });
  bool taskHere = false;
  pool.submit([&] { taskHere = std::this_thread::get_id() == caller; });
  EXPECT_EQ(n, 10);
  EXPECT_TRUE(taskHere);
  EXPECT_FALSE(pool.runQueuedTask());
}

TEST(ThreadPool, TasksRunOnThePoolsThreadsWhileTheCallerWaits) {
  // What the task shares, before the pool: the pool's threads are joined before it goes.
  std::latch started(1), release(1);
  std::atomic<bool> done{false};
  std::thread::id ranOn;
  ThreadPool pool(1);
  pool.submit([&] {
    ranOn = std::this_thread::get_id();
    started.count_down();
    release.wait();  // inline, this would never return
    done = true;
  });
  started.wait();
  EXPECT_NE(ranOn, std::this_thread::get_id());
  EXPECT_FALSE(done.load());
  release.count_down();
  // A loop meanwhile: the caller does it alone or with the thread once the task is done.
  std::atomic<int> chunks{0};
  pool.runChunks(50, [&](std::int64_t) { chunks.fetch_add(1); });
  EXPECT_EQ(chunks.load(), 50);
}

TEST(ThreadPool, ATaskGroupInsideAChunkWhoseTaskLoopsDoesNotDeadlock) {
  // The chunk holds the pool while it waits for a task whose own loop would need the pool: that
  // loop runs inline. When the chunk runs on the caller, it waits until the task has started on
  // the pool's thread; when the pool's thread took the chunk itself (it may, when it is awake
  // first) there is no other thread to start it on, and group.wait() runs it (that wait then
  // held the only pool thread forever: the sanitizer tree's run timed out once in four).
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> inner{0};
  ThreadPool::shared().runChunks(1, [&](std::int64_t) {
    std::latch started(1);
    parallel::TaskGroup group;
    group.run([&] {
      started.count_down();
      parallel::forEach(0, 10, [&](int) { inner.fetch_add(1); });
    });
    if (std::this_thread::get_id() == caller) started.wait();
    group.wait();
  });
  EXPECT_EQ(inner.load(), 10);
}

TEST(ParallelOnThePool, LoopsCoverTheRangeInPiecesOfAtLeastTheGrain) {
  std::vector<std::atomic<int>> seen(10007);
  parallel::forEach(std::int64_t{0}, std::int64_t{10007},
                    [&](std::int64_t i) { seen[static_cast<std::size_t>(i)].fetch_add(1); });
  std::mutex m;
  std::vector<std::pair<std::size_t, std::size_t>> pieces;
  parallel::forRanges(std::size_t{3}, std::size_t{10007}, std::size_t{1000},
                      [&](std::size_t b, std::size_t e) {
                        for (std::size_t i = b; i < e; ++i) seen[i].fetch_add(1);
                        const std::lock_guard lock(m);
                        pieces.emplace_back(b, e);
                      });
  for (std::size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i].load(), i < 3 ? 1 : 2) << i;
  std::sort(pieces.begin(), pieces.end());
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    EXPECT_EQ(pieces[k].first, k == 0 ? 3 : pieces[k - 1].second);
    if (k + 1 < pieces.size()) {
      EXPECT_GE(pieces[k].second - pieces[k].first, 1000u);
    }
  }
  EXPECT_EQ(pieces.back().second, 10007u);
  int empty = 0;
  parallel::forEach(5, 5, [&](int) { ++empty; });
  parallel::forRanges(9, 2, 1, [&](int, int) { ++empty; });
  EXPECT_EQ(empty, 0);
}

TEST(ParallelOnThePool, ATaskGroupWaitsForItsTasksAndRethrowsTheFirstFailure) {
  std::atomic<std::int64_t> sum{0};
  parallel::TaskGroup group;
  for (int t = 0; t < 20; ++t)
    group.run([&, t] { parallel::forEach(0, 100, [&](int i) { sum.fetch_add(t * 100 + i); }); });
  group.wait();
  EXPECT_EQ(sum.load(), std::int64_t{1999} * 2000 / 2);

  parallel::TaskGroup failing;
  std::atomic<int> ran{0};
  for (int t = 0; t < 6; ++t)
    failing.run([&, t] {
      ran.fetch_add(1);
      if (t == 2) throw std::runtime_error("task 2");
    });
  EXPECT_THROW(failing.wait(), std::runtime_error);
  EXPECT_EQ(ran.load(), 6);
  failing.wait();  // the failure is reported once
}

TEST(ParallelOnThePool, PerThreadGivesEachThreadItsOwnValue) {
  parallel::PerThread<std::vector<int>> scratch;
  std::atomic<int> mismatches{0};
  parallel::forEach(0, 2000, [&](int i) {
    std::vector<int>& mine = scratch.local();
    mine.push_back(i);
    if (&scratch.local() != &mine) mismatches.fetch_add(1);
  });
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_EQ(parallel::isolate([] { return 42; }), 42);
}

}  // namespace
}  // namespace boldray
