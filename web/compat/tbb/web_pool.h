#pragma once
// The few oneTBB calls the engine makes, for the WebAssembly build only. Debian 12's oneTBB
// (2021.8) predates oneTBB's Emscripten support, so the web build runs the same loops on a pool
// of pthreads (Web Workers) where the page is cross-origin isolated, and inline where it is not.
// Loops started inside a loop run inline, so the pool never waits on itself.

#include <cstdint>
#include <functional>

namespace tbb::web {

/// Runs `chunk(i)` for every i in [0, chunks) on the pool and the calling thread, and returns
/// when all are done; rethrows the first exception a chunk threw.
void runChunks(std::int64_t chunks, const std::function<void(std::int64_t)>& chunk);

/// Threads that run chunks, the calling one included (1 without threads).
int concurrency();

}  // namespace tbb::web
