// libFuzzer target for the viewer's script parser (`boldray view --script`).

#include <cstdint>
#include <span>

#include "boldray/util/error.h"
#include "fuzz_file.h"
#include "script.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  boldray::fuzz::withFile({data, size}, [](const std::string& path) {
    try {
      for (const auto& command : boldray::viewer::parseScript(path))
        for (std::size_t i = 0; i < command.args.size(); ++i) {
          try {
            (void)boldray::viewer::numberArg(command, i);
          } catch (const boldray::Error&) {
          }
        }
    } catch (const boldray::Error&) {
    }
  });
  return 0;
}
