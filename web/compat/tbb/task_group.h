#pragma once
// Web build: tbb::task_group (see web_pool.h). Tasks run when started, on the calling thread;
// their first exception comes out of wait(), as TBB's does.

#include <exception>
#include <utility>

namespace tbb {

class task_group {
 public:
  template <typename F>
  void run(F&& f) {
    if (failure_) return;
    try {
      std::forward<F>(f)();
    } catch (...) {
      failure_ = std::current_exception();
    }
  }
  void wait() {
    if (failure_) std::rethrow_exception(std::exchange(failure_, nullptr));
  }

 private:
  std::exception_ptr failure_;
};

}  // namespace tbb
