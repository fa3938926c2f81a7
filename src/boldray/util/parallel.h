#pragma once
// The engine's parallel loops, task groups and per-thread scratch, in one place: oneTBB
// natively, and in the WebAssembly build (BOLDRAY_PARALLEL_POOL) the thread pool of
// util/thread_pool.h, which Web Workers run. The engine calls only these.

#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <type_traits>
#include <utility>

#if BOLDRAY_PARALLEL_POOL
#include <algorithm>
#include <condition_variable>
#include <list>
#include <thread>

#include "boldray/util/thread_pool.h"
#else
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>
#endif

namespace boldray::parallel {

// The two implementations have names of their own, so a test may build the pool's beside
// oneTBB's in one program.
#if BOLDRAY_PARALLEL_POOL
inline namespace on_pool {

/// Threads a loop runs on, the caller's included.
inline int concurrency() {
  return ThreadPool::shared().concurrency();
}

/// body(i) for every i in [first, last), spread over the threads.
template <typename Index, typename Body>
requires std::is_integral_v<Index>
void forEach(Index first, Index last, const Body& body) {
  if (!(first < last)) return;
  ThreadPool::shared().runChunks(static_cast<std::int64_t>(last - first),
                                 [&](std::int64_t i) { body(static_cast<Index>(first + i)); });
}

/// body(begin, end) over pieces of [first, last) of at least `grain` indices, a few a thread.
template <typename Index, typename Body>
requires std::is_integral_v<Index>
void forRanges(Index first, Index last, Index grain, const Body& body) {
  if (!(first < last)) return;
  const auto size = static_cast<std::int64_t>(last - first);
  const auto pieces = std::max<std::int64_t>(1, 4 * concurrency());
  const std::int64_t piece =
      std::max<std::int64_t>(std::max<std::int64_t>(1, grain), (size + pieces - 1) / pieces);
  ThreadPool::shared().runChunks((size + piece - 1) / piece, [&](std::int64_t i) {
    body(static_cast<Index>(first + i * piece),
         static_cast<Index>(first + std::min(size, (i + 1) * piece)));
  });
}

/// f() so that the loops it starts do not take other work on this thread meanwhile (the pool
/// runs a loop inside a loop inline, so there is nothing to isolate).
template <typename F>
decltype(auto) isolate(const F& f) {
  return f();
}

/// f() with loops on at most `threads` threads (the pool's size is fixed: all of them).
template <typename F>
void withThreads(int, const F& f) {
  f();
}

/// One T per thread that asks, made on first use.
template <typename T>
class PerThread {
 public:
  T& local() {
    const std::lock_guard lock(mutex_);
    for (auto& [id, value] : values_)
      if (id == std::this_thread::get_id()) return value;
    return values_.emplace_back(std::this_thread::get_id(), T{}).second;
  }

 private:
  std::mutex mutex_;
  std::list<std::pair<std::thread::id, T>> values_;  // a list: references stay valid
};

/// Tasks run on other threads; wait() returns when all have finished and rethrows the first
/// exception one threw.
class TaskGroup {
 public:
  TaskGroup() : state_(std::make_shared<State>()) {}
  ~TaskGroup() { waitForAll(); }

  template <typename F>
  void run(F&& f) {
    {
      const std::lock_guard lock(state_->mutex);
      ++state_->pending;
    }
    ThreadPool::shared().submit([state = state_, task = std::forward<F>(f)]() mutable {
      std::exception_ptr failure;
      try {
        task();
      } catch (...) {
        failure = std::current_exception();
      }
      const std::lock_guard lock(state->mutex);
      if (failure && !state->failure) state->failure = failure;
      if (--state->pending == 0) state->done.notify_all();
    });
  }

  void wait() {
    waitForAll();
    if (state_->failure) std::rethrow_exception(std::exchange(state_->failure, nullptr));
  }

 private:
  struct State {
    std::mutex mutex;
    std::condition_variable done;
    int pending = 0;
    std::exception_ptr failure;
  };
  void waitForAll() {
    while (ThreadPool::shared().runQueuedTask()) {
    }  // help with the queue first: its tasks may be ours
    std::unique_lock lock(state_->mutex);
    state_->done.wait(lock, [&] { return state_->pending == 0; });
  }
  std::shared_ptr<State> state_;
};

}  // namespace on_pool
#else
inline namespace on_tbb {

inline int concurrency() {
  return tbb::this_task_arena::max_concurrency();
}

template <typename Index, typename Body>
requires std::is_integral_v<Index>
void forEach(Index first, Index last, const Body& body) {
  tbb::parallel_for(first, last, body);
}

template <typename Index, typename Body>
requires std::is_integral_v<Index>
void forRanges(Index first, Index last, Index grain, const Body& body) {
  tbb::parallel_for(tbb::blocked_range<Index>(first, last, static_cast<std::size_t>(grain)),
                    [&](const tbb::blocked_range<Index>& r) { body(r.begin(), r.end()); });
}

template <typename F>
decltype(auto) isolate(const F& f) {
  return tbb::this_task_arena::isolate(f);
}

template <typename F>
void withThreads(int threads, const F& f) {
  tbb::task_arena arena(threads);
  arena.execute(f);
}

template <typename T>
class PerThread {
 public:
  T& local() { return values_.local(); }

 private:
  tbb::enumerable_thread_specific<T> values_;
};

class TaskGroup {
 public:
  template <typename F>
  void run(F&& f) {
    group_.run(std::forward<F>(f));
  }
  void wait() { group_.wait(); }

 private:
  tbb::task_group group_;
};

}  // namespace on_tbb
#endif

}  // namespace boldray::parallel
