#include "boldray/io/gzip_index.h"

#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "boldray/util/error.h"

namespace boldray::io {
namespace {

constexpr std::size_t kWindow = 32768;  // deflate's history
constexpr std::size_t kChunk = std::size_t{1} << 16;

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File open(const std::string& path) {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) throwFileError(path, "", "cannot open for reading (missing or no permission)");
  return f;
}

/// A z_stream that is always ended.
struct Inflater {
  z_stream zs{};
  explicit Inflater(int windowBits) {
    if (inflateInit2(&zs, windowBits) != Z_OK) throw Error("zlib: cannot initialise inflate");
  }
  ~Inflater() { inflateEnd(&zs); }
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;
};

[[noreturn]] void corrupt(const std::string& path, const char* field, const z_stream& zs, int rc) {
  throwFileError(path, field,
                 std::string("gzip stream is corrupt (") + (zs.msg ? zs.msg : zError(rc)) + ")");
}

}  // namespace

std::shared_ptr<const GzipIndex> GzipIndex::build(
    const std::string& path, std::int64_t limit, std::int64_t span, const char* field,
    const std::function<void(std::span<const std::uint8_t>)>& sink) {
  auto index = std::make_shared<GzipIndex>();
  index->path_ = path;
  index->field_ = field;
  File f = open(path);
  Inflater z(15 + 32);  // gzip or zlib header, detected
  std::vector<std::uint8_t> input(kChunk), window(kWindow);
  std::int64_t totalIn = 0, totalOut = 0, last = 0;
  int rc = Z_OK;
  bool moreMembers = false;
  while (rc != Z_STREAM_END && totalOut < limit) {
    z.zs.avail_in = static_cast<uInt>(std::fread(input.data(), 1, input.size(), f.get()));
    if (z.zs.avail_in == 0) break;  // the file ends: the caller sees size() < what it needs
    z.zs.next_in = input.data();
    do {
      if (z.zs.avail_out == 0) {  // the window is a ring: output wraps around it
        z.zs.avail_out = kWindow;
        z.zs.next_out = window.data();
      }
      std::uint8_t* const produced = z.zs.next_out;
      totalIn += z.zs.avail_in;
      totalOut += z.zs.avail_out;
      rc = inflate(&z.zs, Z_BLOCK);  // stops at every block's end
      totalIn -= z.zs.avail_in;
      totalOut -= z.zs.avail_out;
      if (rc == Z_NEED_DICT || rc == Z_DATA_ERROR || rc == Z_MEM_ERROR || rc == Z_STREAM_ERROR)
        corrupt(path, field, z.zs, rc);
      if (sink && z.zs.next_out > produced)
        sink({produced, static_cast<std::size_t>(z.zs.next_out - produced)});
      if (rc == Z_STREAM_END) {
        moreMembers = z.zs.avail_in > 0 || std::fgetc(f.get()) != EOF;
        break;
      }
      // At a block's end (not the last block's), far enough from the last point: a new one.
      const bool blockEnd = (z.zs.data_type & 128) && !(z.zs.data_type & 64);
      if (blockEnd && (totalOut == 0 || totalOut - last > span)) {
        Point p{totalOut, totalIn, z.zs.data_type & 7, std::vector<std::uint8_t>(kWindow)};
        const std::size_t left = z.zs.avail_out;  // the oldest bytes of the ring first
        std::memcpy(p.window.data(), window.data() + kWindow - left, left);
        std::memcpy(p.window.data() + left, window.data(), kWindow - left);
        index->points_.push_back(std::move(p));
        last = totalOut;
      }
    } while (z.zs.avail_in != 0 && totalOut < limit);
  }
  if (moreMembers && totalOut < limit) return nullptr;
  index->size_ = std::min(totalOut, limit);
  return index;
}

std::int64_t GzipIndex::heldBytes() const {
  return static_cast<std::int64_t>(points_.size() * (kWindow + sizeof(Point)));
}

void GzipIndex::read(std::int64_t offset, std::span<std::uint8_t> out) const {
  readPieces(offset, out, 1, [](std::int64_t) {});
}

void GzipIndex::readPieces(std::int64_t offset, std::span<std::uint8_t> piece, std::int64_t count,
                           const std::function<void(std::int64_t)>& each) const {
  const auto pieceBytes = static_cast<std::int64_t>(piece.size());
  if (offset < 0 || count < 0 || offset + pieceBytes * count > size_)
    throwFileError(path_, field_, "read outside the inflated data");
  if (piece.empty() || count == 0) return;
  // The last access point at or before `offset`.
  auto at = std::upper_bound(points_.begin(), points_.end(), offset,
                             [](std::int64_t o, const Point& p) { return o < p.out; });
  if (at == points_.begin()) throwFileError(path_, field_, "no access point before the data");
  const Point& p = *std::prev(at);
  File f = open(path_);
  Inflater z(-15);  // raw deflate, from inside the stream
  if (std::fseek(f.get(), static_cast<long>(p.in - (p.bits ? 1 : 0)), SEEK_SET) != 0)
    throwFileError(path_, field_, "seek failed");
  if (p.bits) {
    const int byte = std::fgetc(f.get());
    if (byte == EOF) throwFileError(path_, field_, "read failed");
    inflatePrime(&z.zs, p.bits, byte >> (8 - p.bits));
  }
  inflateSetDictionary(&z.zs, p.window.data(), kWindow);
  std::vector<std::uint8_t> input(kChunk), skip(kChunk);
  std::int64_t toSkip = offset - p.out;
  std::size_t filled = 0;
  for (std::int64_t k = 0; k < count;) {
    if (toSkip > 0) {
      z.zs.next_out = skip.data();
      z.zs.avail_out = static_cast<uInt>(std::min<std::int64_t>(toSkip, kChunk));
    } else {
      z.zs.next_out = piece.data() + filled;
      z.zs.avail_out = static_cast<uInt>(std::min<std::size_t>(piece.size() - filled, 1u << 30));
    }
    const uInt wanted = z.zs.avail_out;
    while (z.zs.avail_out > 0) {
      if (z.zs.avail_in == 0) {
        z.zs.avail_in = static_cast<uInt>(std::fread(input.data(), 1, input.size(), f.get()));
        if (z.zs.avail_in == 0) throwFileError(path_, field_, "the file ends before the data");
        z.zs.next_in = input.data();
      }
      const int rc = inflate(&z.zs, Z_NO_FLUSH);
      if (rc == Z_NEED_DICT || rc == Z_DATA_ERROR || rc == Z_MEM_ERROR || rc == Z_STREAM_ERROR)
        corrupt(path_, field_, z.zs, rc);
      if (rc == Z_STREAM_END && z.zs.avail_out > 0)
        throwFileError(path_, field_, "the stream ends before the data");
    }
    if (toSkip > 0) {
      toSkip -= wanted;
    } else if ((filled += wanted) == piece.size()) {
      each(k++);
      filled = 0;
    }
  }
}

}  // namespace boldray::io
