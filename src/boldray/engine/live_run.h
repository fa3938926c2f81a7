#pragma once
// A run watched while it is acquired (`render --follow`, `view --follow`): volumes taken from a
// folder as they appear (one NIfTI file each, as real-time exports and dcm2niix per volume write
// them), each realigned to a reference volume, added to the live model (model/live_glm.h) and to
// the study's run, and the model's map drawn again — so the study shows the activation the run so
// far supports, and grows by a volume at a time without reading again what it has.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "boldray/engine/options.h"
#include "boldray/engine/study.h"
#include "boldray/model/live_glm.h"
#include "boldray/volume/realign.h"

namespace boldray::engine {

/// How a live run is followed, realigned and modelled.
struct FollowOptions {
  std::string dir;               ///< the folder the volumes appear in, or a 4D .nii that grows
  double timeoutSeconds = 30;    ///< the run ends when nothing new arrives for this long
  int realignTo = 0;             ///< the volume the others are realigned to; −1: none
  double fdLimitMm = 0.5;        ///< Power's framewise displacement above this flags a volume
  bool motionConfounds = false;  ///< the six motion parameters as the model's confounds
  bool censor = false;           ///< flagged volumes are left out of the model
  /// An AR(1) model is refitted every this many volumes (and at the run's end); OLS between.
  int arEvery = 10;
  double pollSeconds = 0.005;
  bool operator==(const FollowOptions&) const = default;
};

/// `load` with its anatomy, when it names none, the followed folder's anat.nii.gz (as
/// `synth --live` writes it; a growing file's: the one beside it); throws an Error when there is
/// none.
LoadOptions withFollowedAnatomy(LoadOptions load, const FollowOptions& follow);

/// Where a live run's volumes come from.
class VolumeSource {
 public:
  virtual ~VolumeSource() = default;
  struct Taken {
    std::string path;      ///< names the volume in messages
    io::NiftiImage image;  ///< the volume, a 3D image
  };
  /// The next complete volume, read, or nothing yet.
  virtual std::optional<Taken> poll(Warnings& warnings) = 0;
};

/// Volumes as they appear in a folder, taken in name order once complete: a `.nii` whose size
/// is what its header declares, or a `.nii.gz` (or a `.nii` of an unknown size) whose size has
/// not changed since the last poll and which reads whole. Hidden files and the temporary names
/// writers rename from are never taken.
class VolumeFolder : public VolumeSource {
 public:
  /// `ignored`: files of the folder that are not volumes (the anatomy beside them).
  explicit VolumeFolder(std::string dir, std::set<std::string> ignored = {});
  /// A file that stays unreadable though its size is stable for a second is passed over with a
  /// warning naming it.
  std::optional<Taken> poll(Warnings& warnings) override;

 private:
  std::string dir_;
  std::set<std::string> taken_;  ///< names taken, passed over or ignored
  struct Seen {
    std::uintmax_t size = 0;
    std::chrono::steady_clock::time_point stableSince;
  };
  std::map<std::string, Seen> seen_;
};

/// The volumes of a 4D `.nii` whose file grows as they are written (its header first, then one
/// volume after another): volume t is taken once the file holds all of its bytes. Its header's
/// dim[4] is not trusted (a writer may give the planned count, or update it). An uncompressed
/// file only: a gzip stream cannot be read while it is written.
class GrowingRunFile : public VolumeSource {
 public:
  explicit GrowingRunFile(std::string path);
  std::optional<Taken> poll(Warnings& warnings) override;

 private:
  std::string path_;
  std::vector<std::uint8_t> header_;  ///< the fixed header, once the file has it
  io::NiftiHeader parsed_;
  std::int64_t next_ = 0;  ///< the next volume
};

/// One volume of a live run, as it was taken in.
struct LiveVolume {
  std::string path;
  RigidMotion motion;  ///< against the reference (zero without realignment)
  double framewiseDisplacementMm = 0;
  bool flagged = false;   ///< its displacement passed FollowOptions::fdLimitMm
  bool censored = false;  ///< flagged and left out of the model (FollowOptions::censor)
  /// Milliseconds from the file found complete: read, realigned, in the model and its map.
  double readMs = 0, realignMs = 0, modelMs = 0;
  std::chrono::steady_clock::time_point found;
};

class LiveRun {
 public:
  /// Loads the anatomy (`load.anatPath`; `load.funcPath` must be empty: the run is the folder's)
  /// and checks the model's options (events or blocks, contrasts). Throws an Error naming the
  /// file or option.
  LiveRun(const LoadOptions& load, const FollowOptions& follow);
  ~LiveRun();

  /// Waits for the next volume (polling the folder) and takes it in; false once nothing new has
  /// arrived for the timeout (the run has ended). A volume on another grid than the first is
  /// refused with a warning naming it, and the run goes on.
  bool next();
  /// Takes the next volume in if one is complete, without waiting: true when one was taken (or
  /// refused). For a caller with a loop of its own (the web page's worker).
  bool takeAvailable();
  const std::shared_ptr<Study>& study() const { return study_; }
  const std::vector<LiveVolume>& volumes() const { return volumes_; }
  /// The model's fit of the volumes so far (null until it can be fitted).
  std::shared_ptr<const GlmResult> result() const { return result_; }
  /// The warnings since the last call.
  Warnings takeWarnings();
  const FollowOptions& follow() const { return follow_; }
  /// How the study is changed (its run attached, a volume appended with the model's picture of
  /// it, at once): by default there and then, on the thread calling next(); else handed to
  /// `apply` to be run in order where no other thread reads the study (the viewer's UI thread,
  /// between frames). The study is changed by no other means.
  void setApply(std::function<void(std::function<void()>)> apply) { apply_ = std::move(apply); }
  /// Makes a next() waiting for a volume return false (from any thread).
  void cancel() { cancelled_ = true; }
  /// What the pictures of the next volumes show of the model — contrast, height threshold,
  /// extent (the viewer's model panel; Study::showModel redraws the current one). Thread-safe.
  void setShown(const ModelShown& shown);

 private:
  void start(const Grid& grid, double trSeconds);
  /// Realigns (or holds, before the reference) and adds a volume read from the folder.
  void takeIn(Volume volume, LiveVolume record);
  void addVolume(Volume volume, LiveVolume record);
  /// The model's picture of the volumes so far.
  std::shared_ptr<const ModelPicture> picture();
  void change(std::function<void()> f) {
    if (apply_)
      apply_(std::move(f));
    else
      f();
  }
  LoadOptions load_;
  FollowOptions follow_;
  std::shared_ptr<Study> study_;
  std::unique_ptr<VolumeSource> source_;  ///< a folder of volumes, or a growing 4D file
  Warnings warnings_;
  std::chrono::steady_clock::time_point lastArrival_;
  std::vector<LiveVolume> volumes_;
  Grid grid_;
  std::optional<Realigner> realigner_;
  /// Volumes before the reference (FollowOptions::realignTo > 0), held until it arrives.
  std::vector<std::pair<Volume, LiveVolume>> waiting_;
  std::vector<model::Event> events_;
  std::vector<std::string> expressions_;  ///< the contrasts (the first is drawn)
  model::LiveDesign designSpec_;
  std::unique_ptr<model::LiveGlm> model_;
  std::shared_ptr<const GlmResult> result_;
  std::vector<float> arRho_;  ///< the last AR(1) refit's coefficients, used until the next
  double trSeconds_ = 0;
  bool started_ = false;  ///< the first volume has fixed the grid and the TR
  std::function<void(std::function<void()>)> apply_;
  std::atomic<bool> cancelled_{false};
  std::mutex shownMutex_;
  std::optional<ModelShown> shown_;  ///< setShown's, else the load's
};

}  // namespace boldray::engine
