// libFuzzer target for colour-map files (NiiVue's JSON control points).

#include <cstdint>
#include <span>

#include "boldray/appearance/colormap.h"
#include "boldray/util/error.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  boldray::fuzz::withFile({data, size}, [](const std::string& path) {
    try {
      const boldray::Colormap map = boldray::loadColormapFile(path, "fuzz");
      (void)map.lookup(0.5);
    } catch (const boldray::Error&) {
    }
  });
  return 0;
}
