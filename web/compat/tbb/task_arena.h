#pragma once
// Web build: tbb::this_task_arena (see web_pool.h): nested loops already run inline.

#include "tbb/web_pool.h"

namespace tbb::this_task_arena {

template <typename F>
auto isolate(const F& f) {
  return f();
}

/// The threads a loop runs on: the pool's and the caller.
inline int max_concurrency() {
  return tbb::web::concurrency();
}

}  // namespace tbb::this_task_arena
