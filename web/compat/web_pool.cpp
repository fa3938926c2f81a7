#include "tbb/web_pool.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#ifdef __EMSCRIPTEN_PTHREADS__
#include <emscripten/threading.h>
#endif

namespace tbb::web {
namespace {

thread_local bool insideChunk = false;

/// One loop: its chunks are taken in order by whichever thread is free.
struct Job {
  std::int64_t chunks = 0;
  const std::function<void(std::int64_t)>* chunk = nullptr;
  std::atomic<std::int64_t> next{0}, done{0};
  std::mutex failureMutex;
  std::exception_ptr failure;

  void work() {
    const bool outer = insideChunk;
    insideChunk = true;
    for (std::int64_t i; (i = next.fetch_add(1)) < chunks;) {
      try {
        (*chunk)(i);
      } catch (...) {
        const std::lock_guard lock(failureMutex);
        if (!failure) failure = std::current_exception();
      }
      done.fetch_add(1);
    }
    insideChunk = outer;
  }
};

#ifdef __EMSCRIPTEN_PTHREADS__
/// Threads made once (the page's cores less the caller) that wait for the next loop. Never
/// destroyed: the module lives as long as the page.
class Pool {
 public:
  Pool() {
    const int threads = std::clamp(emscripten_num_logical_cores(), 1, 16) - 1;
    for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { serve(); });
  }
  int concurrency() const { return static_cast<int>(threads_.size()) + 1; }

  void run(Job& job) {
    const std::lock_guard caller(callerMutex_);  // one loop at a time
    {
      const std::lock_guard lock(mutex_);
      job_ = &job;
      ++generation_;
    }
    wake_.notify_all();
    job.work();
    std::unique_lock lock(mutex_);
    finished_.wait(lock, [&] { return job.done.load() == job.chunks && busy_ == 0; });
    job_ = nullptr;
  }

 private:
  void serve() {
    std::uint64_t seen = 0;
    for (;;) {
      Job* job = nullptr;
      {
        std::unique_lock lock(mutex_);
        wake_.wait(lock, [&] { return generation_ != seen; });
        seen = generation_;
        if (!job_) continue;
        job = job_;
        ++busy_;
      }
      job->work();
      {
        const std::lock_guard lock(mutex_);
        --busy_;
      }
      finished_.notify_all();
    }
  }

  std::vector<std::thread> threads_;
  std::mutex callerMutex_, mutex_;
  std::condition_variable wake_, finished_;
  Job* job_ = nullptr;
  std::uint64_t generation_ = 0;
  int busy_ = 0;
};

Pool& pool() {
  static Pool* p = new Pool;
  return *p;
}
#endif

}  // namespace

int concurrency() {
#ifdef __EMSCRIPTEN_PTHREADS__
  return pool().concurrency();
#else
  return 1;
#endif
}

void runChunks(std::int64_t chunks, const std::function<void(std::int64_t)>& chunk) {
  Job job;
  job.chunks = chunks;
  job.chunk = &chunk;
#ifdef __EMSCRIPTEN_PTHREADS__
  if (insideChunk) {
    job.work();  // a loop inside a loop: the threads are busy with the outer one
  } else {
    pool().run(job);
  }
#else
  job.work();
#endif
  if (job.failure) std::rethrow_exception(job.failure);
}

}  // namespace tbb::web
