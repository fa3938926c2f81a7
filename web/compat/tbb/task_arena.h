#pragma once
// Web build: tbb::this_task_arena::isolate (see web_pool.h): nested loops already run inline.

namespace tbb::this_task_arena {

template <typename F>
auto isolate(const F& f) {
  return f();
}

}  // namespace tbb::this_task_arena
