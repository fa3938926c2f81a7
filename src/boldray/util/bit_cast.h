#pragma once
// std::bit_cast, also where the standard library lacks it (Emscripten 3.1.6's libc++, the web
// build): GCC and clang both provide the builtin that <bit> wraps.

namespace boldray {

template <typename To, typename From>
requires(sizeof(To) == sizeof(From)) constexpr To bitCast(const From& from) noexcept {
  return __builtin_bit_cast(To, from);
}

}  // namespace boldray
