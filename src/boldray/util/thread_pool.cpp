#include "boldray/util/thread_pool.h"

#include <algorithm>
#include <atomic>
#include <exception>

#ifdef __EMSCRIPTEN_PTHREADS__
#include <emscripten/threading.h>
#endif

namespace boldray {
namespace {

thread_local bool insideChunk = false;

}  // namespace

/// One loop: its chunks are taken in order by whichever thread is free.
struct ThreadPool::Job {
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

ThreadPool::ThreadPool(int threads) {
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { serve(); });
}

ThreadPool::~ThreadPool() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

ThreadPool& ThreadPool::shared() {
#if defined(__EMSCRIPTEN_PTHREADS__)
  static ThreadPool* pool = new ThreadPool(std::clamp(emscripten_num_logical_cores(), 1, 16) - 1);
#elif defined(__EMSCRIPTEN__)
  static ThreadPool* pool = new ThreadPool(0);  // a build without threads
#else
  static ThreadPool* pool =
      new ThreadPool(std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 16) - 1);
#endif
  return *pool;
}

void ThreadPool::runChunks(std::int64_t chunks, const std::function<void(std::int64_t)>& chunk) {
  Job job;
  job.chunks = chunks;
  job.chunk = &chunk;
  // Inline: a loop inside a loop (the threads are busy with the outer one), and a loop while
  // another caller's runs (a task's, say): waiting for it could wait on ourselves.
  std::unique_lock caller(callerMutex_, std::defer_lock);
  if (insideChunk || threads_.empty() || !caller.try_lock()) {
    job.work();
  } else {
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
  if (job.failure) std::rethrow_exception(job.failure);
}

void ThreadPool::submit(std::function<void()> task) {
  if (threads_.empty()) {
    task();
    return;
  }
  {
    const std::lock_guard lock(mutex_);
    tasks_.push_back(std::move(task));
  }
  wake_.notify_one();
}

bool ThreadPool::runQueuedTask() {
  std::function<void()> task;
  {
    const std::lock_guard lock(mutex_);
    if (tasks_.empty()) return false;
    task = std::move(tasks_.front());
    tasks_.pop_front();
  }
  task();
  return true;
}

void ThreadPool::serve() {
  std::uint64_t seen = 0;
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || (job_ && generation_ != seen) || !tasks_.empty(); });
    if (stop_) return;
    if (job_ && generation_ != seen) {  // a loop first: its caller is waiting for it
      seen = generation_;
      Job* job = job_;
      ++busy_;
      lock.unlock();
      job->work();
      lock.lock();
      --busy_;
      finished_.notify_all();
      continue;
    }
    std::function<void()> task = std::move(tasks_.front());
    tasks_.pop_front();
    lock.unlock();
    task();  // a task group's task catches its own exceptions
    lock.lock();
  }
}

}  // namespace boldray
