#pragma once
// Random access into a gzip file, as zlib's examples/zran.c does it: one pass inflates the
// stream and keeps an access point about every `span` bytes of output, where a deflate block
// starts — the compressed bit position and the 32 KiB of output before it (deflate's window).
// A read starts inflating at the access point before it, so it inflates at most `span` bytes
// it does not want. An on-demand run then holds the index (32 KiB per point), not the run.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace boldray::io {

class GzipIndex {
 public:
  /// Inflates `path` (one gzip member) up to `limit` bytes, keeping an access point every
  /// `span` bytes and handing each inflated piece to `sink` in order. Null when the file has
  /// more members (pigz): read it whole instead. Throws an Error naming `field` when the stream
  /// is corrupt.
  static std::shared_ptr<const GzipIndex> build(
      const std::string& path, std::int64_t limit, std::int64_t span, const char* field,
      const std::function<void(std::span<const std::uint8_t>)>& sink = {});

  /// Inflated bytes the index covers (the file's, or `limit`).
  std::int64_t size() const { return size_; }
  std::size_t accessPoints() const { return points_.size(); }
  /// Bytes held: the access points' windows.
  std::int64_t heldBytes() const;
  /// Fills `out` with the inflated bytes from `offset` (within size()). Safe from any thread.
  void read(std::int64_t offset, std::span<std::uint8_t> out) const;
  /// Reads `count` consecutive pieces of `piece.size()` bytes from `offset` in one pass (from one
  /// access point, not one per piece), each into `piece`, calling `each(k)` once piece k is
  /// there. Safe from any thread.
  void readPieces(std::int64_t offset, std::span<std::uint8_t> piece, std::int64_t count,
                  const std::function<void(std::int64_t)>& each) const;

 private:
  struct Point {
    std::int64_t out;                  ///< inflated offset where the block starts
    std::int64_t in;                   ///< compressed offset of its first whole byte
    int bits;                          ///< bits of the byte before `in` that belong to the block
    std::vector<std::uint8_t> window;  ///< the 32 KiB inflated before `out`
  };
  std::string path_;
  const char* field_ = "data";
  std::vector<Point> points_;
  std::int64_t size_ = 0;
};

}  // namespace boldray::io
