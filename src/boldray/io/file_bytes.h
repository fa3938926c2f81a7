#pragma once
// Reading bytes from files that may be gzip-compressed. Compression is detected by the gzip
// magic bytes, never by the file name, so `x.nii` holding gzip data and `x.nii.gz` holding
// plain data both read correctly.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace boldray::io {

/// True when the file starts with the gzip magic (1f 8b).
bool isGzipFile(const std::string& path);

/// Up to `maxBytes` bytes from the start of the (decompressed) file; fewer when it is shorter.
std::vector<std::uint8_t> readPrefix(const std::string& path, std::size_t maxBytes);

/// Fills `out` with the (decompressed) file's bytes from `offset` on, streaming past the bytes
/// before `offset` (never holding them). Throws an Error naming `field` when the file ends early
/// — `offsetField` when it ends before `offset` — or its gzip stream is corrupt. Never reads
/// more than offset + out.size() decompressed bytes, so a gzip bomb costs no more than that.
void readExact(const std::string& path, std::int64_t offset, std::span<std::uint8_t> out,
               const char* field, const char* offsetField = nullptr);

/// Fills `out` with the first decompressed bytes of a gzip file: libdeflate for whole members
/// (several times zlib's speed), zlib streaming when a member runs past the end of `out`
/// (trailing data, a gzip bomb) or for the precise error on a damaged stream.
void readGzipPrefix(const std::string& path, std::span<std::uint8_t> out, const char* field);

/// Throws "FILE: FIELD: file is truncated: needs N bytes (data from byte O), has H".
[[noreturn]] void throwTruncated(const std::string& path, const char* field, std::int64_t offset,
                                 std::int64_t need, std::int64_t have);

/// The whole of a small text file (`what` says which, for the error): a label list, a table.
/// Throws Error naming the file when it cannot be read or holds more than `maxBytes`.
std::string readTextFile(const std::string& path, const char* what,
                         std::size_t maxBytes = 64u << 20);

/// Whether `path` exists as a regular file.
bool fileExists(const std::string& path);

/// A whole file mapped read-only (mmap): pages are read when first touched and the kernel may
/// drop them again, so a large uncompressed run costs only the parts in use.
struct MappedFile {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  MappedFile() = default;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();
};
/// Maps `path`; null when it cannot be mapped (an empty file, a pipe): read it instead.
std::shared_ptr<const MappedFile> mapFile(const std::string& path);

/// The temporary name `path` is written under before it is renamed to `path`: `path` + ".part",
/// or with the process id for a writer that may meet another process's of the same output (a
/// movie's frames, from two exports).
std::string partialPath(const std::string& path, bool perProcess = false);
/// Whether a file name is one `partialPath` gives: what a killed writer leaves behind.
bool isPartialName(std::string_view fileName);

/// Renames a finished temporary file `tmp` to `path`; removes it and throws naming `path` when
/// that fails.
void renameIntoPlace(const std::string& tmp, const std::string& path);

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so a
/// reader never sees a half-written file under the final name.
void writeFileAtomically(const std::string& path, std::span<const std::uint8_t> bytes);
/// The same for text (a page, a record, a table).
void writeFileAtomically(const std::string& path, std::string_view text);

}  // namespace boldray::io
