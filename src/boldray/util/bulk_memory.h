#pragma once
// Large buffers backed by huge pages. On the virtual machines boldray is measured on, a 4 KiB
// page fault costs ~10 µs, so first touching a 1 GB buffer costs ~2.8 s in faults alone — more
// than inflating a run into it; backed by 2 MiB transparent huge pages it costs ~0.07 s. Loading
// at disk speed needs this for every buffer the size of a run.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

namespace boldray {

/// Buffers at least this large are worth huge pages.
inline constexpr std::size_t kBulkBytes = std::size_t{4} << 20;

/// Asks the kernel to back the whole pages of [p, p + bytes) with transparent huge pages where
/// it can (Linux madvise(MADV_HUGEPAGE); a no-op elsewhere or for small ranges). Call it before
/// the memory is first touched.
void adviseHugePages(const void* p, std::size_t bytes);

/// `v.resize(n)`, with a new buffer of kBulkBytes or more advised for huge pages before it is
/// touched.
template <typename T>
void resizeBulk(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity() && n * sizeof(T) >= kBulkBytes) {
    std::vector<T> fresh;
    fresh.reserve(n);
    adviseHugePages(fresh.data(), n * sizeof(T));
    fresh.assign(v.begin(), v.end());
    v.swap(fresh);
  }
  v.resize(n);
}

/// While alive, faults in the pages of [p, p + bytes) on a thread of its own, from the end
/// backwards, as the caller fills the buffer from the start (Linux MADV_POPULATE_WRITE: page
/// tables only, nothing written, so it races with nothing). On the virtual machines boldray is
/// measured on, the kernel's zeroing of fresh pages costs about as much as inflating a run into
/// them; this way the two overlap. A no-op for small buffers or where the kernel cannot.
class BackgroundPrefault {
 public:
  BackgroundPrefault(void* p, std::size_t bytes);
  ~BackgroundPrefault();
  BackgroundPrefault(const BackgroundPrefault&) = delete;
  BackgroundPrefault& operator=(const BackgroundPrefault&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// An uninitialized array of `n` bytes (advised for huge pages when large): for data about to
/// be overwritten whole, where zero-filling first would touch every page twice.
struct BulkBytes {
  std::unique_ptr<std::uint8_t[]> bytes;
  std::size_t size = 0;
  explicit BulkBytes(std::size_t n = 0);
  std::uint8_t* data() { return bytes.get(); }
  const std::uint8_t* data() const { return bytes.get(); }
};

}  // namespace boldray
