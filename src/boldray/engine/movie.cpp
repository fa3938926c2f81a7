#include "boldray/engine/movie.h"

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "boldray/io/file_bytes.h"
#include "boldray/util/error.h"
#include "boldray/util/process.h"
#include "boldray/util/progress.h"

namespace boldray::engine {
namespace fs = std::filesystem;
namespace {

volatile std::sig_atomic_t gInterrupted = 0;

void onSignal(int) {
  gInterrupted = 1;
}

bool endsWith(const std::string& s, const char* suffix) {
  const std::string t = suffix;
  return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
}

bool ffmpegAvailable() {
  for (const char* dir : {"/usr/bin", "/usr/local/bin", "/bin"})
    if (::access((std::string(dir) + "/ffmpeg").c_str(), X_OK) == 0) return true;
  return false;
}

std::string frameName(const std::string& dir, int i) {
  char name[32];
  std::snprintf(name, sizeof name, "/frame_%05d.png", i);
  return dir + name;
}

}  // namespace

MovieFormat movieFormatOf(const std::string& output) {
  if (endsWith(output, ".mp4")) return MovieFormat::Mp4;
  if (endsWith(output, ".gif")) return MovieFormat::Gif;
  return MovieFormat::PngSequence;
}

MovieWriter::MovieWriter(std::string output, int frameCount, double fps)
    : output_(std::move(output)),
      format_(movieFormatOf(output_)),
      frameCount_(frameCount),
      fps_(fps) {
  while (!output_.empty() && output_.back() == '/') output_.pop_back();
  if (output_.empty()) throw Error("--output: empty");
  if (format_ != MovieFormat::PngSequence && !ffmpegAvailable())
    throw Error(output_ +
                ": MP4 and GIF are encoded by ffmpeg, which is not installed "
                "(apt-get install ffmpeg), or give a folder for a PNG sequence");
  temp_ = io::partialPath(output_, true);
  std::error_code ec;
  fs::remove_all(temp_, ec);
  fs::create_directories(temp_);
  gInterrupted = 0;
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

MovieWriter::~MovieWriter() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::error_code ec;
  fs::remove_all(temp_, ec);
  fs::remove(temp_ + (format_ == MovieFormat::Mp4 ? ".mp4" : ".gif"), ec);
}

void MovieWriter::add(const io::Rgb8Image& frame) {
  if (gInterrupted) throw Interrupted("interrupted: " + output_ + " was not written");
  io::writePng(frameName(temp_, written_++), frame);
}

void MovieWriter::finish() {
  if (gInterrupted) throw Interrupted("interrupted: " + output_ + " was not written");
  if (written_ != frameCount_)
    throw Error("movie: " + std::to_string(written_) + " of " + std::to_string(frameCount_) +
                " frames made");
  std::error_code ec;
  if (format_ == MovieFormat::PngSequence) {
    fs::remove_all(output_, ec);  // replace an older export of the same name
    fs::rename(temp_, output_);
    finished_ = true;
    return;
  }
  const std::string encoded = temp_ + (format_ == MovieFormat::Mp4 ? ".mp4" : ".gif");
  const std::string rate = std::to_string(fps_);
  std::vector<std::string> argv = {"ffmpeg",     "-loglevel", "error", "-y",
                                   "-framerate", rate,        "-i",    temp_ + "/frame_%05d.png"};
  if (format_ == MovieFormat::Mp4) {
    // H.264 in yuv420p plays everywhere; its width and height must be even.
    for (const char* a : {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-pix_fmt",
                          "yuv420p", "-crf", "18", "-movflags", "+faststart"})
      argv.emplace_back(a);
  } else {
    // One palette made for the whole clip, then used for every frame.
    for (const char* a :
         {"-filter_complex", "[0:v]split[a][b];[a]palettegen[p];[b][p]paletteuse", "-loop", "0"})
      argv.emplace_back(a);
  }
  argv.push_back(encoded);
  Progress progress("encoding " + output_, 1);
  if (const int status = runProgram(argv); status != 0)
    throw Error(output_ + ": ffmpeg failed (exit status " + std::to_string(status) + ")");
  progress.update(1);
  if (gInterrupted) throw Interrupted("interrupted: " + output_ + " was not written");
  fs::rename(encoded, output_);
  finished_ = true;
}

int movieFrameCount(const MovieSpec& spec, std::int64_t timePoints) {
  return spec.turntable ? spec.frames
                        : static_cast<int>((timePoints - 1) * spec.framesPerVolume + 1);
}

void writeMovie(const MovieSpec& spec, const std::string& output, std::int64_t timePoints,
                const OrbitCamera& camera, int width, int height,
                const std::function<void(const OrbitCamera&, double, Frame&)>& draw,
                const std::function<void(int, int)>& afterFrame) {
  if (!spec.turntable && timePoints < 2) throw Error("a time movie needs a functional run");
  const int frames = movieFrameCount(spec, timePoints);
  MovieWriter writer(output, frames, spec.fps);
  OrbitCamera turned = camera;
  Frame frame(width, height);
  for (int i = 0; i < frames; ++i) {
    if (spec.turntable) turned.azimuthDeg = camera.azimuthDeg + 360.0 * i / frames;
    draw(turned, spec.turntable ? -1.0 : static_cast<double>(i) / spec.framesPerVolume, frame);
    writer.add(toRgb8(frame));
    afterFrame(i + 1, frames);
  }
  writer.finish();
}

}  // namespace boldray::engine
