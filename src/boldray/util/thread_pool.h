#pragma once
// A pool of threads for the WebAssembly build, where Debian 12's oneTBB (2021.8, older than
// oneTBB's Emscripten support) cannot go: the same loops and task groups as util/parallel.h on
// a few std::threads (Web Workers in the browser). It builds and is tested natively too; the
// native engine itself runs on oneTBB. A loop started inside a loop's chunk, or while another
// thread's loop holds the pool, runs inline on its thread, so the pool never waits on itself.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace boldray {

class ThreadPool {
 public:
  /// `threads` threads besides the callers (0: everything runs on the calling thread).
  explicit ThreadPool(int threads);
  ~ThreadPool();  ///< joins the threads (queued tasks not yet started are dropped)
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// The pool the web build's facade uses: the page's logical cores less the caller (none in
  /// a build without threads). Never destroyed.
  static ThreadPool& shared();

  /// Threads that run chunks, the calling one included.
  int concurrency() const { return static_cast<int>(threads_.size()) + 1; }

  /// Runs `chunk(i)` for every i in [0, chunks) on the pool and the calling thread, and returns
  /// when all are done; rethrows the first exception a chunk threw.
  void runChunks(std::int64_t chunks, const std::function<void(std::int64_t)>& chunk);

  /// Runs `task` on a pool thread (at once on the caller without threads).
  void submit(std::function<void()> task);
  /// Runs one task of the queue on the calling thread; false when the queue is empty.
  bool runQueuedTask();

 private:
  struct Job;
  void serve();

  std::vector<std::thread> threads_;
  std::mutex callerMutex_;  ///< held by the one loop that has the threads
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  Job* job_ = nullptr;
  std::uint64_t generation_ = 0;  ///< of the loop in job_
  int busy_ = 0;                  ///< threads working on job_
  std::deque<std::function<void()>> tasks_;
  bool stop_ = false;
};

}  // namespace boldray
