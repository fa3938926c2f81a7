#include "boldray/util/bulk_memory.h"

#include <algorithm>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace boldray {

void adviseHugePages(const void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (bytes < kBulkBytes || p == nullptr) return;
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) / page * page;
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) / page * page;
  // Advice only: where the kernel has no huge pages the buffer works as before.
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

BackgroundPrefault::BackgroundPrefault(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  constexpr std::size_t kWorthIt = std::size_t{64} << 20;
  if (bytes < kWorthIt || p == nullptr) return;
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) / page * page;
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) / page * page;
  thread_ = std::thread([this, begin, end] {
    constexpr std::uintptr_t kStep = std::uintptr_t{8} << 20;  // four huge pages
    for (std::uintptr_t hi = end; hi > begin && !stop_.load(std::memory_order_relaxed);) {
      const std::uintptr_t lo = hi - std::min(kStep, hi - begin);
      // EINVAL on kernels before 5.14: the filler faults its pages in itself, as before.
      if (madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_POPULATE_WRITE) != 0) return;
      hi = lo;
    }
  });
#else
  (void)p;
  (void)bytes;
#endif
}

BackgroundPrefault::~BackgroundPrefault() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

BulkBytes::BulkBytes(std::size_t n) : bytes(new std::uint8_t[n]), size(n) {
  adviseHugePages(bytes.get(), n);
}

}  // namespace boldray
