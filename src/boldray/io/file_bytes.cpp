#include "boldray/io/file_bytes.h"

#include <fcntl.h>
#include <libdeflate.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "boldray/util/bulk_memory.h"
#include "boldray/util/error.h"

namespace boldray::io {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

FilePtr openForReading(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throwFileError(path, "", "is a folder, not a file");
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) throwFileError(path, "", "cannot open for reading (missing or no permission)");
  return f;
}

/// Streams the decompressed bytes of a gzip file (all members, as pigz writes them) into a
/// callback until it returns false or the stream ends. Returns the number of bytes produced.
/// `outChunk` sizes the output buffer: a header read needs a few hundred bytes, not 256 KiB
/// (uninitialized buffers: zeroing them dominated small reads).
template <typename Sink>
std::int64_t inflateFile(const std::string& path, const char* field, Sink&& sink,
                         std::size_t outChunk = std::size_t{1} << 18) {
  FilePtr f = openForReading(path);
  z_stream zs{};
  if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK) throw Error("zlib: cannot initialise inflate");
  std::error_code ec;
  const auto fileSize = std::filesystem::file_size(path, ec);
  const std::size_t inChunk =
      std::min<std::size_t>(std::size_t{1} << 18, ec ? 1 << 18 : fileSize + 1);
  outChunk = std::clamp<std::size_t>(outChunk, 1024, std::size_t{1} << 18);
  struct Buffer {
    std::unique_ptr<std::uint8_t[]> bytes;
    std::size_t n;
    std::uint8_t* data() { return bytes.get(); }
    std::size_t size() const { return n; }
  };
  Buffer in{std::unique_ptr<std::uint8_t[]>(new std::uint8_t[inChunk]), inChunk};
  Buffer out{std::unique_ptr<std::uint8_t[]>(new std::uint8_t[outChunk]), outChunk};
  std::int64_t produced = 0;
  bool wantMore = true;
  bool streamEnded = false;
  try {
    while (wantMore) {
      if (zs.avail_in == 0) {
        const std::size_t n = std::fread(in.data(), 1, in.size(), f.get());
        if (n == 0) break;
        zs.next_in = in.data();
        zs.avail_in = static_cast<uInt>(n);
      }
      if (streamEnded) {
        // Another gzip member may follow (pigz, concatenated files); anything else ends the data.
        if (zs.avail_in < 2 || zs.next_in[0] != 0x1f || zs.next_in[1] != 0x8b) break;
        inflateReset(&zs);
        streamEnded = false;
      }
      zs.next_out = out.data();
      zs.avail_out = static_cast<uInt>(out.size());
      const int rc = inflate(&zs, Z_NO_FLUSH);
      if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) {
        const std::string why = zs.msg ? zs.msg : "corrupt data";
        throwFileError(path, field, "gzip stream is corrupt (" + why + ")");
      }
      const std::size_t got = out.size() - zs.avail_out;
      produced += static_cast<std::int64_t>(got);
      if (got > 0) wantMore = sink(out.data(), got);
      if (rc == Z_STREAM_END) streamEnded = true;
    }
  } catch (...) {
    inflateEnd(&zs);
    throw;
  }
  inflateEnd(&zs);
  return produced;
}

}  // namespace

void throwTruncated(const std::string& path, const char* field, std::int64_t offset,
                    std::int64_t need, std::int64_t have) {
  throwFileError(path, field,
                 "file is truncated: needs " + std::to_string(offset + need) +
                     " bytes (data from byte " + std::to_string(offset) + "), has " +
                     std::to_string(have));
}

bool isGzipFile(const std::string& path) {
  FilePtr f = openForReading(path);
  unsigned char magic[2] = {0, 0};
  return std::fread(magic, 1, 2, f.get()) == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
}

std::string readTextFile(const std::string& path, const char* what, std::size_t maxBytes) {
  const FilePtr f = openForReading(path);
  std::string text;
  char buffer[1 << 16];
  for (std::size_t got; (got = std::fread(buffer, 1, sizeof buffer, f.get())) > 0;) {
    if (text.size() + got > maxBytes)
      throwFileError(path, "",
                     std::string("too large for ") + what + " (over " +
                         std::to_string(maxBytes >> 20) + " MB)");
    text.append(buffer, got);
  }
  if (std::ferror(f.get())) throwFileError(path, "", std::string("cannot read ") + what);
  return text;
}

bool fileExists(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

std::vector<std::uint8_t> readPrefix(const std::string& path, std::size_t maxBytes) {
  std::vector<std::uint8_t> bytes;
  if (isGzipFile(path)) {
    inflateFile(
        path, "gzip",
        [&](const std::uint8_t* p, std::size_t n) {
          const std::size_t take = std::min(n, maxBytes - bytes.size());
          bytes.insert(bytes.end(), p, p + take);
          return bytes.size() < maxBytes;
        },
        maxBytes);
  } else {
    FilePtr f = openForReading(path);
    // No more than the file holds: the extension scan asks for up to 1 MiB of a small file.
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    bytes.resize(ec ? maxBytes : std::min<std::size_t>(maxBytes, size));
    bytes.resize(std::fread(bytes.data(), 1, bytes.size(), f.get()));
  }
  return bytes;
}

void readExact(const std::string& path, std::int64_t offset, std::span<std::uint8_t> out,
               const char* field, const char* offsetField) {
  const auto need = static_cast<std::int64_t>(out.size());
  auto truncated = [&](std::int64_t have) {
    if (offsetField && have <= offset)
      throwFileError(path, offsetField,
                     std::to_string(offset) + " is past the end of the data (the file holds " +
                         std::to_string(have) + " bytes)");
    throwTruncated(path, field, offset, need, have);
  };
  if (!isGzipFile(path)) {
    std::error_code ec;
    const auto size = static_cast<std::int64_t>(std::filesystem::file_size(path, ec));
    if (ec) throwFileError(path, field, "cannot read the file size");
    if (size < offset + need) truncated(size);
    FilePtr f = openForReading(path);
    if (std::fseek(f.get(), static_cast<long>(offset), SEEK_SET) != 0 ||
        std::fread(out.data(), 1, out.size(), f.get()) != out.size())
      throwFileError(path, field, "read failed");
    return;
  }
  std::int64_t skipped = 0, filled = 0;
  // After the data is complete, read on a little so that zlib checks the member's CRC; a huge
  // trailing stream (gzip bomb) is not followed.
  std::int64_t trailingBudget = 1 << 20;
  const std::int64_t produced = inflateFile(path, field, [&](const std::uint8_t* p, std::size_t n) {
    auto len = static_cast<std::int64_t>(n);
    if (skipped < offset) {
      const std::int64_t s = std::min(len, offset - skipped);
      skipped += s;
      p += s;
      len -= s;
    }
    const std::int64_t take = std::min(len, need - filled);
    std::copy(p, p + take, out.data() + filled);
    filled += take;
    if (filled == need) trailingBudget -= len - take;
    return filled < need || trailingBudget > 0;
  });
  if (filled < need) truncated(produced);
}

void readGzipPrefix(const std::string& path, std::span<std::uint8_t> buffer, const char* field) {
  std::error_code ec;
  const auto compressedSize = std::filesystem::file_size(path, ec);
  if (ec) throwFileError(path, field, "cannot read the file size");
  BulkBytes in(compressedSize);  // overwritten whole: no zero-filling
  {
    FilePtr f = openForReading(path);
    if (std::fread(in.data(), 1, in.size, f.get()) != in.size)
      throwFileError(path, field, "read failed");
  }
  struct Freer {
    void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
  };
  std::unique_ptr<libdeflate_decompressor, Freer> d(libdeflate_alloc_decompressor());
  std::size_t inPos = 0, outPos = 0;
  bool whole = d != nullptr;
  const BackgroundPrefault prefault(buffer.data(), buffer.size());  // while it is inflated into
  while (whole && outPos < buffer.size() && inPos + 2 <= in.size && in.data()[inPos] == 0x1f &&
         in.data()[inPos + 1] == 0x8b) {
    std::size_t inUsed = 0, outUsed = 0;
    const libdeflate_result r = libdeflate_gzip_decompress_ex(
        d.get(), in.data() + inPos, in.size - inPos, buffer.data() + outPos, buffer.size() - outPos,
        &inUsed, &outUsed);
    if (r != LIBDEFLATE_SUCCESS) whole = false;
    inPos += inUsed;
    outPos += outUsed;
  }
  if (whole && outPos == buffer.size()) return;
  // Slow path: streams, stops at `count`, and says exactly what is wrong with a damaged file.
  in = BulkBytes();
  readExact(path, 0, buffer, field);
}

MappedFile::~MappedFile() {
  if (data) munmap(const_cast<std::uint8_t*>(data), size);
}

std::shared_ptr<const MappedFile> mapFile(const std::string& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return nullptr;
  struct stat st {};
  std::shared_ptr<MappedFile> mapped;
  if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    void* p = mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
    if (p != MAP_FAILED) {
      mapped = std::make_shared<MappedFile>();
      mapped->data = static_cast<const std::uint8_t*>(p);
      mapped->size = static_cast<std::size_t>(st.st_size);
    }
  }
  close(fd);  // the mapping keeps the file
  return mapped;
}

std::string partialPath(const std::string& path, bool perProcess) {
  return path + (perProcess ? ".part-" + std::to_string(::getpid()) : ".part");
}

bool isPartialName(std::string_view fileName) {
  return fileName.ends_with(".part") || fileName.find(".part-") != std::string_view::npos;
}

void writeFileAtomically(const std::string& path, std::span<const std::uint8_t> bytes) {
  const std::string tmp = partialPath(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throwFileError(path, "", "cannot open for writing");
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out) {
      std::remove(tmp.c_str());
      throwFileError(path, "", "write failed (disk full?)");
    }
  }
  renameIntoPlace(tmp, path);
}

void writeFileAtomically(const std::string& path, std::string_view text) {
  writeFileAtomically(path, {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
}

void renameIntoPlace(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throwFileError(path, "", "cannot rename the temporary file into place: " + ec.message());
  }
}

}  // namespace boldray::io
