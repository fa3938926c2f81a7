#pragma once
// Web build: tbb::enumerable_thread_specific (see web_pool.h): one T per thread that asks.

#include <list>
#include <mutex>
#include <thread>
#include <utility>

namespace tbb {

template <typename T>
class enumerable_thread_specific {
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

}  // namespace tbb
