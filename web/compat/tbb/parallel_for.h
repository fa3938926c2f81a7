#pragma once
// Web build: tbb::parallel_for over an index range or a blocked_range (see web_pool.h).

#include <algorithm>
#include <cstdint>
#include <type_traits>

#include "tbb/blocked_range.h"
#include "tbb/web_pool.h"

namespace tbb {

template <typename Index, typename Body>
requires std::is_integral_v<Index>
void parallel_for(Index first, Index last, const Body& body) {
  if (!(first < last)) return;
  web::runChunks(static_cast<std::int64_t>(last - first),
                 [&](std::int64_t i) { body(static_cast<Index>(first + i)); });
}

template <typename Value, typename Body>
void parallel_for(const blocked_range<Value>& range, const Body& body) {
  if (range.empty()) return;
  // Pieces of at least the grain, a few per thread, as TBB's partitioner would make.
  const auto size = static_cast<std::int64_t>(range.size());
  const auto pieces = std::max<std::int64_t>(1, 4 * web::concurrency());
  const std::int64_t piece = std::max<std::int64_t>(static_cast<std::int64_t>(range.grainsize()),
                                                    (size + pieces - 1) / pieces);
  web::runChunks((size + piece - 1) / piece, [&](std::int64_t i) {
    const Value b = static_cast<Value>(range.begin() + i * piece);
    const Value e = static_cast<Value>(range.begin() + std::min(size, (i + 1) * piece));
    body(blocked_range<Value>(b, e, range.grainsize()));
  });
}

}  // namespace tbb
