// NIfTI load throughput (MB/s of voxel data) beside `gzip -dc` of the same file.
// The file: $BOLDRAY_BENCH_FILE, default out/data/dataset2/func.nii.gz (`boldray synth`).

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "boldray/io/nifti_reader.h"

namespace {

std::string benchFile() {
  const char* f = std::getenv("BOLDRAY_BENCH_FILE");
  return f && *f ? f : "out/data/dataset2/func.nii.gz";
}

void BM_ReadNifti(benchmark::State& state) {
  const std::string path = benchFile();
  std::int64_t bytes = 0;
  for (auto _ : state) {
    const boldray::io::NiftiImage image = boldray::io::readNifti(path);
    bytes = static_cast<std::int64_t>(image.data.size());
    benchmark::DoNotOptimize(image.data.data());
  }
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_ReadNifti)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GzipDc(benchmark::State& state) {
  const std::string path = benchFile();
  const std::int64_t bytes = boldray::io::readNiftiInfo(path).header.dataBytes;
  const std::string command = "gzip -dc '" + path + "' > /dev/null";
  for (auto _ : state)
    if (std::system(command.c_str()) != 0) state.SkipWithError("gzip -dc failed");
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_GzipDc)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
