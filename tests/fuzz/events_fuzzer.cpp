// libFuzzer target for the BIDS events.tsv reader (rest flags of a run from onsets and durations).

#include <cstdint>
#include <span>

#include "boldray/volume/activity.h"
#include "fuzz_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  boldray::fuzz::withFile({data, size}, [](const std::string& path) {
    try {
      boldray::restFromEventsTsv(path, 120, 2.0, 6.0);
    } catch (const boldray::Error&) {
    }
  });
  return 0;
}
