#pragma once
// The fuzz targets' way to hand an input to code that reads a file: an in-memory file
// (memfd), named by its /proc/self/fd path.

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <span>
#include <string>

namespace boldray::fuzz {

/// Calls `read(path)` with `bytes` as the file at `path`; does nothing if no memfd can be made.
template <typename Read>
void withFile(std::span<const std::uint8_t> bytes, Read&& read) {
  const int fd = memfd_create("boldray-fuzz", 0);
  if (fd < 0) return;
  if (write(fd, bytes.data(), bytes.size()) == static_cast<ssize_t>(bytes.size()))
    read("/proc/self/fd/" + std::to_string(fd));
  close(fd);
}

}  // namespace boldray::fuzz
