#pragma once
// Checked integer arithmetic for sizes read from files: every product of header fields goes
// through these before anything is allocated.

#include <cstdint>
#include <optional>

namespace boldray {

/// a·b, or empty on signed 64-bit overflow.
inline std::optional<std::int64_t> checkedMul(std::int64_t a, std::int64_t b) {
  std::int64_t r;
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}

/// a+b, or empty on signed 64-bit overflow.
inline std::optional<std::int64_t> checkedAdd(std::int64_t a, std::int64_t b) {
  std::int64_t r;
  if (__builtin_add_overflow(a, b, &r)) return std::nullopt;
  return r;
}

}  // namespace boldray
