// libFuzzer target for scene files (--scene: frontend/command_line.h's sceneWords), with every
// option name known, so that each entry is turned into words.

#include <cstdint>
#include <span>
#include <string>

#include "boldray/frontend/command_line.h"
#include "boldray/util/error.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  boldray::fuzz::withFile({data, size}, [](const std::string& path) {
    try {
      (void)boldray::frontend::sceneWords(path, [](const std::string&) { return true; });
    } catch (const boldray::Error&) {
    }
  });
  return 0;
}
