#include "boldray/volume/functional_series.h"

#include <algorithm>
#include <cstring>

#include "boldray/util/bulk_memory.h"
#include "boldray/util/parallel.h"
#include "boldray/volume/weighted_sum.h"

namespace boldray {

FunctionalSeries FunctionalSeries::load(const io::NiftiSource& source, TimePointStorage storage,
                                        Warnings& warnings, const io::ReadOptions& options) {
  io::ReadOptions read = options;
  read.indexGzip = storage == TimePointStorage::OnDemand;  // held: the index, not the run
  io::NiftiImage image = io::readNifti(source, read);
  warnings.insert(warnings.end(), image.info.warnings.begin(), image.info.warnings.end());
  Grid grid = gridFromHeader(image.header(), source.path, warnings);
  return FunctionalSeries(std::move(image), grid, storage);
}

FunctionalSeries::FunctionalSeries(io::NiftiImage image, Grid grid, TimePointStorage storage)
    : raw_(std::move(image)), grid_(grid), storage_(storage) {
  const io::NiftiHeader& h = raw_.header();
  timePoints_ = h.volumes;
  trSeconds_ = h.repetitionTimeSeconds();
  toffsetSeconds_ = std::isfinite(h.toffset) ? h.toffset * h.secondsPerTimeUnit() : 0.0;
  const bool keptAsStored =
      h.datatype == io::DataType::Float32 || io::bytesPerVoxel(h.datatype) < int(sizeof(float));
  if (storage_ == TimePointStorage::Preload && !keptAsStored) holdAsFloat32();
}

FunctionalSeries FunctionalSeries::growing(const Grid& grid, double trSeconds,
                                           std::int64_t expectedTimePoints) {
  io::NiftiImage image;
  io::NiftiHeader& h = image.info.header;
  h.dim = {4, grid.dims[0], grid.dims[1], grid.dims[2], 0, 1, 1, 1};
  h.datatype = io::DataType::Float32;
  h.bitpix = 32;
  h.pixdim = {1, 1, 1, 1, trSeconds, 0, 0, 0};
  h.xyztUnits = 2 | 8;  // mm, s
  h.voxelsPerVolume = grid.voxelCount();
  image.held = true;
  FunctionalSeries series(std::move(image), grid, TimePointStorage::Preload);
  series.trSeconds_ = trSeconds;
  series.expectedTimePoints_ = std::max<std::int64_t>(1, expectedTimePoints);
  return series;
}

void FunctionalSeries::append(const Volume& volume) {
  if (volume.grid.dims != grid_.dims || volume.voxels.size() != std::size_t(grid_.voxelCount()))
    throw Error("a volume of " + std::to_string(volume.grid.dims[0]) + "x" +
                std::to_string(volume.grid.dims[1]) + "x" + std::to_string(volume.grid.dims[2]) +
                " voxels cannot join a run of " + std::to_string(grid_.dims[0]) + "x" +
                std::to_string(grid_.dims[1]) + "x" + std::to_string(grid_.dims[2]));
  const std::size_t size = volume.voxels.size() * sizeof(float);
  const std::size_t held = std::size_t(timePoints_) * size;
  if (!growingBytes_ || growingBytes_->size < held + size) {
    // Room for the run expected (at most 2 GiB of address space at once, which a machine with
    // little memory still grants), then for twice the run: appending stays one volume's copy on
    // average, and the pages are not touched until written.
    const std::size_t expected = std::min(std::size_t(expectedTimePoints_) * size,
                                          std::max(std::size_t{1} << 31, 16 * size));
    auto larger = std::make_shared<BulkBytes>(std::max(2 * held, expected));
    if (held > 0) std::memcpy(larger->data(), raw_.borrowed.data(), held);
    growingBytes_ = std::move(larger);
  }
  std::memcpy(growingBytes_->data() + held, volume.voxels.data(), size);
  ++timePoints_;
  io::NiftiHeader& h = raw_.info.header;
  h.dim[4] = timePoints_;
  h.volumes = timePoints_;
  h.dataBytes = std::int64_t(held + size);
  raw_.borrowed = {growingBytes_->data(), held + size};
  raw_.owner = growingBytes_;
}

void FunctionalSeries::holdAsFloat32() {
  const std::int64_t perVolume = grid_.voxelCount();
  auto floats = std::make_shared<BulkBytes>(static_cast<std::size_t>(perVolume * timePoints_) *
                                            sizeof(float));
  auto* out = reinterpret_cast<float*>(floats->data());
  // Time points convert independently: all cores (init is measured against gzip -dc).
  parallel::forEach(std::int64_t{0}, timePoints_, [&](std::int64_t t) {
    io::convertToFloat(raw_.header(), raw_.volumeBytes(t), out + t * perVolume);
  });
  io::NiftiImage converted;
  converted.info = raw_.info;
  io::NiftiHeader& h = converted.info.header;
  h.datatype = io::DataType::Float32;
  h.sclSlope = 0;  // applied
  h.sclInter = 0;
  h.dataBytes = static_cast<std::int64_t>(floats->size);
  converted.borrowed = {floats->data(), floats->size};
  converted.owner = std::move(floats);
  converted.held = true;
  raw_ = std::move(converted);
}

const Volume& FunctionalSeries::volumeAt(std::int64_t t) {
  if (t < 0 || t >= timePoints_)
    throw Error("time point " + std::to_string(t) + " is outside 0.." +
                std::to_string(timePoints_ - 1));
  for (auto it = cache_.begin(); it != cache_.end(); ++it)
    if (it->time == t) {
      cache_.splice(cache_.begin(), cache_, it);
      return cache_.front().volume;
    }
  const std::int64_t perVolume = grid_.voxelCount() * std::int64_t(sizeof(float));
  const auto capacity =
      static_cast<std::size_t>(std::max<std::int64_t>(1, cacheBytes_ / perVolume));
  if (cache_.size() < capacity)
    cache_.emplace_front();
  else  // the least recently used lends its buffer
    cache_.splice(cache_.begin(), cache_, std::prev(cache_.end()));
  while (cache_.size() > capacity) cache_.pop_back();
  Cached& c = cache_.front();
  c.time = -1;  // a failed conversion leaves no stale entry
  convertInto(t, c.volume);
  c.time = t;
  return c.volume;
}

std::vector<std::uint8_t>& FunctionalSeries::inflated() {
  // One per thread, whichever of convertInto and weightedSumInto reads: a thread reads one time
  // point at a time (the blocks of both are isolated).
  thread_local std::vector<std::uint8_t> bytes;
  return bytes;
}

void FunctionalSeries::convertInto(std::int64_t t, Volume& out) const {
  // Into the same buffer each time, in parallel blocks: a switch of time point costs no
  // allocation (with its page faults) and a fraction of a millisecond.
  out.grid = grid_;
  resizeBulk(out.voxels, static_cast<std::size_t>(grid_.voxelCount()));
  const io::NiftiHeader& h = raw_.header();
  const auto bytesPerVoxel = static_cast<std::size_t>(io::bytesPerVoxel(h.datatype));
  const std::span<const std::uint8_t> bytes = raw_.volumeBytes(t, inflated());
  // Isolated: a thread that waits here runs only these blocks, never another task of a caller's
  // parallel loop that would reuse its scratch volume (callers convert into thread-local ones).
  parallel::isolate([&] {
    parallel::forRanges(
        std::size_t{0}, out.voxels.size(), std::size_t{1} << 16, [&](std::size_t b, std::size_t e) {
          io::convertToFloat(h, bytes.subspan(b * bytesPerVoxel, (e - b) * bytesPerVoxel),
                             out.voxels.data() + b);
        });
  });
}

void FunctionalSeries::weightedSumInto(std::span<const WeightedTime> terms, Volume& out) const {
  out.grid = grid_;
  resizeBulk(out.voxels, static_cast<std::size_t>(grid_.voxelCount()));
  const io::NiftiHeader& h = raw_.header();
  const auto bytesPerVoxel = static_cast<std::size_t>(io::bytesPerVoxel(h.datatype));
  double weight = 0;
  for (const WeightedTime& term : terms) weight += term.weight;
  constexpr std::size_t kBlock = 8192;
  const auto inBlocks = [&](auto&& f) {  // f(first voxel, count ≤ kBlock), on all cores
    parallel::isolate([&] {              // as in convertInto: callers hold thread-local buffers
      parallel::forRanges(std::size_t{0}, out.voxels.size(), kBlock,
                          [&](std::size_t first, std::size_t end) {
                            for (std::size_t b = first; b < end; b += kBlock)
                              f(b, std::min(kBlock, end - b));
                          });
    });
  };
  // Adds voxels [b, b + n) of the terms whose bytes are `bytes` into `sum`.
  const auto addTerms = [&](std::size_t b, std::size_t n,
                            std::span<const std::span<const std::uint8_t>> bytes,
                            std::span<const WeightedTime> of, double* sum) {
    float values[kBlock];
    for (std::size_t k = 0; k < of.size(); ++k) {
      io::convertToFloat(h, bytes[k].subspan(b * bytesPerVoxel, n * bytesPerVoxel), values);
      addWeighted(values, n, of[k].weight, sum);
    }
  };
  if (!raw_.index) {
    // Held or mapped bytes, used where they are, block by block: a block's sums and values stay
    // in cache, where converting whole time points first would stream each through memory thrice.
    std::vector<std::span<const std::uint8_t>> bytes;
    for (const WeightedTime& term : terms) bytes.push_back(raw_.volumeBytes(term.time));
    inBlocks([&](std::size_t b, std::size_t n) {
      double sum[kBlock];
      std::fill(sum, sum + n, 0.0);
      addTerms(b, n, bytes, terms, sum);
      divideIntoFloats(sum, n, weight, out.voxels.data() + b);
    });
    return;
  }
  // An indexed run: one time point inflated at a time, so that a thread holds one time point's
  // bytes and the sums (a volume of doubles), not a time point per term; the same sums in the
  // same order. Consecutive time points (a smoothing window) are inflated in one pass.
  thread_local std::vector<double> sums;
  resizeBulk(sums, out.voxels.size());
  double* sum = sums.data();  // (a thread_local named in the blocks would be each thread's own)
  std::fill(sum, sum + sums.size(), 0.0);
  for (std::size_t k = 0, next = 1; k < terms.size(); k = next++) {
    while (next < terms.size() && terms[next].time == terms[next - 1].time + 1) ++next;
    raw_.forEachVolume(
        terms[k].time, std::int64_t(next - k), inflated(),
        [&](std::int64_t t, std::span<const std::uint8_t> volume) {
          const std::span<const std::uint8_t> bytes[1] = {volume};
          const auto term = terms.subspan(k + std::size_t(t - terms[k].time), 1);
          inBlocks([&](std::size_t b, std::size_t n) { addTerms(b, n, bytes, term, sum + b); });
        });
  }
  inBlocks([&](std::size_t b, std::size_t n) {
    divideIntoFloats(sum + b, n, weight, out.voxels.data() + b);
  });
}

Volume FunctionalSeries::convertedVolume(std::int64_t t) const {
  Volume v;
  convertInto(t, v);
  return v;
}

float FunctionalSeries::valueAt(std::int64_t t, std::int64_t index) const {
  const io::NiftiHeader& h = raw_.header();
  const auto bytes = static_cast<std::size_t>(io::bytesPerVoxel(h.datatype));
  float value = 0;
  std::uint8_t raw[16];
  const std::span<std::uint8_t> voxel(raw, bytes);
  raw_.copyBytes((t * h.voxelsPerVolume + index) * std::int64_t(bytes), voxel);
  io::convertToFloat(h, voxel, &value);
  return value;
}

std::vector<float> FunctionalSeries::timeCourse(std::int64_t index) const {
  std::vector<float> values(static_cast<std::size_t>(timePoints_));
  for (std::int64_t t = 0; t < timePoints_; ++t)
    values[static_cast<std::size_t>(t)] = valueAt(t, index);
  return values;
}

Volume FunctionalSeries::meanVolume(std::int64_t first, std::int64_t count) {
  if (count < 1 || first < 0 || first + count > timePoints_)
    throw Error("baseline volumes " + std::to_string(first) + ".." +
                std::to_string(first + count - 1) + " are outside the run (0.." +
                std::to_string(timePoints_ - 1) + ")");
  Volume mean;
  mean.grid = grid_;
  std::vector<double> sum(static_cast<std::size_t>(grid_.voxelCount()), 0.0);
  for (std::int64_t t = first; t < first + count; ++t) {
    const Volume& v = volumeAt(t);
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += v.voxels[i];
  }
  mean.voxels.resize(sum.size());
  for (std::size_t i = 0; i < sum.size(); ++i)
    mean.voxels[i] = static_cast<float>(sum[i] / static_cast<double>(count));
  return mean;
}

void FunctionalSeries::setGrid(const Grid& grid) {
  grid_ = grid;
  for (Cached& c : cache_) c.volume.grid = grid;
}

std::int64_t FunctionalSeries::heldBytes() const {
  // Mapped voxels are the file's pages, not memory held.
  const std::int64_t bytes = raw_.held    ? static_cast<std::int64_t>(raw_.bytes().size())
                             : raw_.index ? raw_.index->heldBytes()
                                          : 0;
  std::int64_t cached = 0;
  for (const Cached& c : cache_) cached += static_cast<std::int64_t>(c.volume.voxels.size() * 4);
  return bytes + cached;
}

}  // namespace boldray
