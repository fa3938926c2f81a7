// libFuzzer target for the NIfTI reader: header parsing and validation, extensions, voxel
// conversion, and the whole file path (gzip sniffing and inflation) through an in-memory file.
// Built by scripts/fuzz.sh with clang-14; any crash, sanitizer report or leak is a bug.

#include <cstdint>
#include <string>
#include <vector>

#include "boldray/io/nifti_reader.h"
#include "fuzz_file.h"

namespace {

void parseInMemory(std::span<const std::uint8_t> bytes) {
  using namespace boldray;
  Warnings warnings;
  try {
    const io::NiftiHeader h = io::parseNiftiHeader(bytes, "fuzz", warnings);
    io::checkExtensions(bytes, h, "fuzz", warnings);
    if (h.singleFile && h.dataBytes <= (std::int64_t{1} << 24) &&
        h.voxOffset + h.dataBytes <= static_cast<std::int64_t>(bytes.size())) {
      std::vector<float> out(static_cast<std::size_t>(h.voxelsPerVolume * h.volumes));
      io::convertToFloat(h,
                         bytes.subspan(static_cast<std::size_t>(h.voxOffset),
                                       static_cast<std::size_t>(h.dataBytes)),
                         out.data());
    }
  } catch (const Error&) {
  }
}

void readAsFile(std::span<const std::uint8_t> bytes) {
  boldray::fuzz::withFile(bytes, [](const std::string& path) {
    boldray::io::ReadOptions options;
    options.maxDataBytes = std::int64_t{64} << 20;  // keep each input cheap
    try {
      boldray::io::readNifti(path, options);
    } catch (const boldray::Error&) {
    }
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  parseInMemory(bytes);
  readAsFile(bytes);
  return 0;
}
