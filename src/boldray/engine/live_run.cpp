#include "boldray/engine/live_run.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "boldray/io/file_bytes.h"
#include "boldray/io/nifti_reader.h"
#include "boldray/volume/macrocell_grid.h"

namespace boldray::engine {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// A followed path that names a NIfTI file (a growing run), not a folder, there yet or not.
bool isRunFileName(const std::string& path) {
  return path.ends_with(".nii") || path.ends_with(".nii.gz");
}

bool isVolumeName(const std::string& name) {
  return !name.empty() && name[0] != '.' && !io::isPartialName(name) &&
         (name.ends_with(".nii") || name.ends_with(".nii.gz"));
}

/// How long a stable file may stay unreadable before it is passed over.
constexpr double kUnreadableSeconds = 1.0;

/// A live run's events: the file's, or the block design's over four hours (the run's length is
/// not known ahead).
constexpr double kLiveHorizonSeconds = 4 * 3600;

const std::vector<std::string> kMotionNames = {"trans_x", "trans_y", "trans_z",
                                               "rot_x",   "rot_y",   "rot_z"};

/// The picture of a model that cannot be fitted yet: nothing shown.
std::shared_ptr<const ModelPicture> emptyPicture(const Grid& grid, double trSeconds,
                                                 model::DesignMatrix design,
                                                 const std::vector<model::Event>& events,
                                                 const std::string& expression) {
  auto result = std::make_shared<GlmResult>();
  result->grid = grid;
  result->repetitionTimeSeconds = trSeconds;
  result->design = std::move(design);
  result->events = events;
  result->fit.regressors = result->design.columnCount();
  auto picture = std::make_shared<ModelPicture>();
  picture->result = result;
  picture->shownContrast.expression = picture->shownContrast.label = expression;
  picture->zCutoff = std::numeric_limits<double>::infinity();
  picture->map = result->volumeOf({});
  picture->z = picture->map;
  picture->mapCells = buildMacrocellGrid(picture->map, kActivityCellVoxels);
  for (std::size_t c = 0; c < result->design.columnCount(); ++c) picture->nuisance.push_back(c);
  return picture;
}

/// The names of those of `paths` that lie in `dir` (the files beside the volumes).
std::set<std::string> filesOfTheFolder(const std::string& dir,
                                       const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::set<std::string> names;
  std::error_code error;
  for (const std::string& path : paths) {
    if (path.empty()) continue;
    if (fs::equivalent(fs::path(path).parent_path().empty() ? "." : fs::path(path).parent_path(),
                       dir, error))
      names.insert(fs::path(path).filename().string());
  }
  return names;
}

std::string dimsText(const std::array<std::int64_t, 3>& d) {
  return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
}

}  // namespace

LoadOptions withFollowedAnatomy(LoadOptions load, const FollowOptions& follow) {
  if (!load.anatPath.empty() || load.anatMemory) return load;
  const std::filesystem::path followed(follow.dir);
  const std::string beside =
      ((isRunFileName(follow.dir) ? followed.parent_path() : followed) / "anat.nii.gz").string();
  if (!io::fileExists(beside))
    throw Error("--follow " + follow.dir + ": give --anat FILE (the folder has no anat.nii.gz)");
  load.anatPath = beside;
  return load;
}

VolumeFolder::VolumeFolder(std::string dir, std::set<std::string> ignored)
    : dir_(std::move(dir)), taken_(std::move(ignored)) {}

std::optional<VolumeSource::Taken> VolumeFolder::poll(Warnings& warnings) {
  namespace fs = std::filesystem;
  std::error_code error;
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_, error)) {
    const std::string name = entry.path().filename().string();
    if (isVolumeName(name) && !taken_.contains(name) && entry.is_regular_file(error))
      names.push_back(name);
  }
  if (error) return std::nullopt;  // the folder is not there (yet), or is being written
  if (names.empty()) return std::nullopt;
  // The first in name order: a later one waits for it, so the run keeps its order.
  const std::string name = *std::min_element(names.begin(), names.end());
  const std::string path = (fs::path(dir_) / name).string();
  const std::uintmax_t size = fs::file_size(path, error);
  if (error) return std::nullopt;
  const auto now = Clock::now();
  const auto [at, fresh] = seen_.try_emplace(name, Seen{size, now});
  Seen& seen = at->second;
  if (seen.size != size) seen = {size, now};
  const bool stable = !fresh && seen.size == size;
  const bool compressed = name.ends_with(".gz");
  if (!compressed) {
    // The header says how long the file is: a file still being written is shorter.
    try {
      const io::NiftiFileInfo info = io::readNiftiInfo(io::NiftiSource(path));
      if (std::int64_t(size) < info.header.voxOffset + info.header.dataBytes) return std::nullopt;
    } catch (const Error&) {
      if (!stable) return std::nullopt;  // its header may not be written yet
    }
  } else if (!stable) {
    return std::nullopt;
  }
  try {
    Taken taken{path, io::readNifti(io::NiftiSource(path))};
    taken_.insert(name);
    seen_.erase(name);
    return taken;
  } catch (const Error& e) {
    if (std::chrono::duration<double>(now - seen.stableSince).count() < kUnreadableSeconds)
      return std::nullopt;
    warnings.push_back(std::string(e.what()) + ": left out of the live run");
    taken_.insert(name);
    seen_.erase(name);
    return std::nullopt;
  }
}

GrowingRunFile::GrowingRunFile(std::string path) : path_(std::move(path)) {
  if (path_.ends_with(".gz"))
    throw Error(path_ +
                ": a growing run must be an uncompressed .nii (a gzip stream cannot be "
                "read while it is written)");
}

namespace {

/// Sets dim[0] and dim[4] of a fixed NIfTI header (its own byte order) to 3 and 1: one volume.
void makeOneVolume(std::vector<std::uint8_t>& header, const io::NiftiHeader& parsed) {
  const bool swap = parsed.bigEndian != (std::endian::native == std::endian::big);
  const auto put = [&](std::size_t at, std::int64_t value, std::size_t bytes) {
    for (std::size_t b = 0; b < bytes; ++b) {
      const std::size_t k = swap ? bytes - 1 - b : b;  // the value's byte b, little end first
      header[at + k] = std::uint8_t((std::uint64_t(value) >> (8 * b)) & 0xff);
    }
  };
  const std::size_t dim = parsed.version == 1 ? 40 : 16, width = parsed.version == 1 ? 2 : 8;
  put(dim, 3, width);
  put(dim + 4 * width, 1, width);
}

}  // namespace

std::optional<VolumeSource::Taken> GrowingRunFile::poll(Warnings& warnings) {
  namespace fs = std::filesystem;
  std::error_code error;
  const std::uintmax_t size = fs::file_size(path_, error);
  if (error) return std::nullopt;  // not there yet
  if (header_.empty()) {
    // The header alone (the file is shorter than it declares until its last volume is written).
    std::vector<std::uint8_t> first(std::min<std::size_t>(std::size_t(size), io::kMaxHeaderBytes));
    std::ifstream in(path_, std::ios::binary);
    in.read(reinterpret_cast<char*>(first.data()), std::streamsize(first.size()));
    if (!in || first.size() < 348) return std::nullopt;
    Warnings headerWarnings;
    try {
      parsed_ = io::parseNiftiHeader(first, path_, headerWarnings);
    } catch (const Error&) {
      if (first.size() < io::kMaxHeaderBytes) return std::nullopt;  // half-written yet
      throw;
    }
    if (!parsed_.singleFile)
      throw Error(path_ + ": a growing run must be one .nii file, not a .hdr/.img pair");
    warnings.insert(warnings.end(), headerWarnings.begin(), headerWarnings.end());
    header_.assign(first.begin(), first.begin() + (parsed_.version == 1 ? 348 : 540));
    makeOneVolume(header_, parsed_);
  }
  const std::int64_t bytes = parsed_.voxelsPerVolume * io::bytesPerVoxel(parsed_.datatype);
  const std::int64_t at = parsed_.voxOffset + next_ * bytes;
  if (std::int64_t(size) < at + bytes) return std::nullopt;  // volume next_ is not all there
  auto image = std::make_shared<io::NiftiMemoryImage>();
  image->name = path_;
  image->header = header_;
  auto voxels = std::make_shared<std::vector<std::uint8_t>>(std::size_t(bytes));
  std::ifstream in(path_, std::ios::binary);
  in.seekg(at);
  in.read(reinterpret_cast<char*>(voxels->data()), std::streamsize(bytes));
  if (!in) return std::nullopt;
  image->voxels = *voxels;
  image->owner = voxels;
  char name[64];
  std::snprintf(name, sizeof name, " (volume %lld)", static_cast<long long>(next_));
  ++next_;
  return Taken{path_ + name,
               io::readNifti(io::NiftiSource(std::shared_ptr<const io::NiftiMemoryImage>(image)))};
}

LiveRun::LiveRun(const LoadOptions& load, const FollowOptions& follow)
    : load_(load),
      follow_(follow),
      source_(isRunFileName(follow.dir)
                  ? std::unique_ptr<VolumeSource>(std::make_unique<GrowingRunFile>(follow.dir))
                  : std::make_unique<VolumeFolder>(
                        follow.dir, filesOfTheFolder(follow.dir, {load.anatPath, load.eventsPath,
                                                                  load.model.maskPath,
                                                                  load.model.confoundsPath}))),
      lastArrival_(Clock::now()) {
  if (!load.funcPath.empty() || load.funcMemory)
    throw Error("--follow takes the run from its folder: give no --func");
  if (follow.dir.empty()) throw Error("--follow: give the folder the volumes appear in");
  if (!(follow.timeoutSeconds > 0)) throw Error("--follow-timeout must be more than 0 s");
  if (load.model.smoothFwhmMm > 0)
    throw Error("--follow: the live model does not smooth (give no --smooth-fwhm)");
  // The model's events are read now, so that a bad file fails before the run starts.
  events_ = modelEvents(glmOptionsOf(load), kLiveHorizonSeconds, warnings_);
  LoadOptions anatomy = load;
  anatomy.glm = false;
  anatomy.eventsPath.clear();
  anatomy.blocks.clear();
  study_ = Study::load(anatomy);
  warnings_.insert(warnings_.end(), study_->warnings().begin(), study_->warnings().end());
}

LiveRun::~LiveRun() = default;

Warnings LiveRun::takeWarnings() {
  Warnings out;
  out.swap(warnings_);
  return out;
}

bool LiveRun::next() {
  while (!cancelled_) {
    if (takeAvailable()) return true;
    if (std::chrono::duration<double>(Clock::now() - lastArrival_).count() > follow_.timeoutSeconds)
      return false;
    std::this_thread::sleep_for(std::chrono::duration<double>(follow_.pollSeconds));
  }
  return false;
}

bool LiveRun::takeAvailable() {
  std::optional<VolumeSource::Taken> taken = source_->poll(warnings_);
  if (!taken) return false;
  lastArrival_ = Clock::now();
  LiveVolume record;
  record.path = taken->path;
  record.found = Clock::now();
  Warnings gridWarnings;
  const Grid grid = gridFromHeader(taken->image.header(), taken->path, gridWarnings);
  if (taken->image.header().volumes != 1) {
    warnings_.push_back(taken->path + ": dim[4] " + std::to_string(taken->image.header().volumes) +
                        " volumes; a followed folder takes one volume a file: left out");
    return true;
  }
  if (started_ && !grid.matches(grid_)) {
    warnings_.push_back(taken->path + ": " +
                        (grid.dims != grid_.dims ? "dim[1..3] " + dimsText(grid.dims) +
                                                       " is not the run's " + dimsText(grid_.dims)
                                                 : "its sform/qform places it elsewhere than the "
                                                   "run's first volume") +
                        ": left out of the live run");
    return true;
  }
  Volume volume = volumeFromImage(taken->image, 0, grid);
  record.readMs = millisecondsSince(record.found);
  if (!started_) {
    warnings_.insert(warnings_.end(), gridWarnings.begin(), gridWarnings.end());
    const double tr =
        load_.repetitionTimeSeconds.value_or(taken->image.header().repetitionTimeSeconds());
    if (!(tr > 0))
      throw Error(taken->path + ": pixdim[4]: no TR: give --tr (the live model needs it)");
    start(grid, tr);
  }
  takeIn(std::move(volume), std::move(record));
  return true;
}

void LiveRun::start(const Grid& grid, double trSeconds) {
  grid_ = grid;
  trSeconds_ = trSeconds;
  started_ = true;
  // Room for the run the events plan (and a quarter more): its voxels are not moved as it grows.
  double end = 0;
  for (const model::Event& e : events_) end = std::max(end, e.onsetSeconds + e.durationSeconds);
  const auto expected = std::int64_t(std::clamp(1.25 * end / trSeconds, 64.0, 4096.0));
  change([study = study_, grid, trSeconds, expected] {
    study->attachLiveRun(FunctionalSeries::growing(grid, trSeconds, expected));
  });
  model::LiveDesign design{events_, trSeconds, load_.model.design, {}};
  if (follow_.motionConfounds) design.confoundNames = kMotionNames;
  expressions_ = load_.model.contrasts;
  if (expressions_.empty())
    expressions_.push_back(model::makeDesign(events_, 2, trSeconds, load_.model.design).names[0]);
  designSpec_ = design;
}

void LiveRun::takeIn(Volume volume, LiveVolume record) {
  const auto index = std::int64_t(volumes_.size() + waiting_.size());
  if (follow_.realignTo > 0 && !realigner_) {
    if (index < follow_.realignTo) {  // held until the reference arrives
      waiting_.emplace_back(std::move(volume), std::move(record));
      return;
    }
    realigner_.emplace(volume);
    std::vector<std::pair<Volume, LiveVolume>> held;
    held.swap(waiting_);
    for (auto& [v, r] : held) addVolume(std::move(v), std::move(r));
  } else if (follow_.realignTo == 0 && !realigner_) {
    realigner_.emplace(volume);
  }
  addVolume(std::move(volume), std::move(record));
}

void LiveRun::addVolume(Volume volume, LiveVolume record) {
  const auto index = std::int64_t(volumes_.size());
  const auto realignStart = Clock::now();
  if (realigner_ && index != follow_.realignTo) {
    const RigidMotion previous = volumes_.empty() ? RigidMotion{} : volumes_.back().motion;
    record.motion = realigner_->estimate(volume, previous).motion;
    volume = realigner_->resample(volume, record.motion);
  }
  record.realignMs = millisecondsSince(realignStart);
  record.framewiseDisplacementMm =
      volumes_.empty() ? 0 : framewiseDisplacementMm(volumes_.back().motion, record.motion);
  record.flagged = record.framewiseDisplacementMm > follow_.fdLimitMm;
  record.censored = record.flagged && follow_.censor;
  const auto modelStart = Clock::now();
  if (!model_) {
    // The model's voxels: the mask's, or where the first volume shows the brain.
    const std::vector<std::int64_t> voxels =
        load_.model.maskPath.empty() ? voxelsAbove(volume.voxels, 0.2) : [&] {
          const std::vector<std::int64_t> mask = voxelsOfMask(load_.model.maskPath, grid_);
          return voxelsAbove(volume.voxels, 0, &mask);
        }();
    if (voxels.empty()) throw Error(record.path + ": no voxel is bright enough to be brain");
    model_ = std::make_unique<model::LiveGlm>(designSpec_, voxels, grid_.dims);
  }
  const Vec3& t = record.motion.translationMm;
  const Vec3& r = record.motion.rotationRad;
  const double motion[6] = {t.x, t.y, t.z, r.x, r.y, r.z};
  model_->add(volume.voxels.data(),
              follow_.motionConfounds ? std::span<const double>(motion) : std::span<const double>(),
              record.censored);
  // The volume and the picture of the model with it, together: a study whose run is longer than
  // its model's design is never seen.
  change([study = study_, volume = std::make_shared<const Volume>(std::move(volume)),
          picture = picture()] {
    study->appendLiveVolume(*volume);
    study->setLiveModel(picture);
  });
  record.modelMs = millisecondsSince(modelStart);
  volumes_.push_back(std::move(record));
}

void LiveRun::setShown(const ModelShown& shown) {
  std::lock_guard lock(shownMutex_);
  shown_ = shown;
}

std::shared_ptr<const ModelPicture> LiveRun::picture() {
  const double tr = trSeconds_;
  if (!model_->canFit())
    return emptyPicture(grid_, tr, model_->design(), events_, expressions_.front());
  const model::NoiseModel noise = load_.model.noise;
  model::ArEstimate ar;
  ar.smooth = maskedSmoothing(load_.model.arSmoothFwhmMm, grid_, model_->voxels());
  const std::int64_t n = model_->added();
  const bool refit =
      noise == model::NoiseModel::Ar1 && (arRho_.empty() || n % std::max(1, follow_.arEvery) == 0);
  if (noise == model::NoiseModel::Ar1 && !refit) ar.given = &arRho_;
  auto result = std::make_shared<GlmResult>();
  result->grid = grid_;
  result->repetitionTimeSeconds = tr;
  result->design = model_->design();
  result->events = events_;
  result->fit = model_->fit(noise, ar);
  if (refit) arRho_ = result->fit.rho;
  for (const std::string& e : expressions_)
    result->contrasts.push_back(makeContrast(e, result->design, result->fit));
  result_ = result;
  std::optional<ModelShown> shown;
  {
    std::lock_guard lock(shownMutex_);
    shown = shown_;
  }
  if (shown) {  // the model panel's choice, drawn as Study::showModel draws it
    try {
      const LoadOptions drawn = withModelShown(load_, *shown);
      const GlmContrast contrast = shown->contrast.empty()
                                       ? result->contrasts.front()
                                       : makeContrast(shown->contrast, result->design, result->fit);
      return std::make_shared<const ModelPicture>(
          drawModel(result, contrast, drawn.model, drawn.clusters));
    } catch (const Error& e) {  // a contrast the panel mistyped: said, and the run goes on
      warnings_.push_back(std::string(e.what()) + ": the live run shows its first contrast");
      std::lock_guard lock(shownMutex_);
      shown_.reset();
    }
  }
  return std::make_shared<const ModelPicture>(
      drawModel(result, result->contrasts.front(), load_.model, load_.clusters));
}

}  // namespace boldray::engine
