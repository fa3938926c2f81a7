#include "boldray/util/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace boldray {

bool stderrIsTerminal() {
  return isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, std::int64_t total, double showAfterSeconds)
    : label_(std::move(label)),
      total_(total > 0 ? total : 1),
      visible_(stderrIsTerminal()),
      start_(std::chrono::steady_clock::now()),
      showAfter_(showAfterSeconds) {}

Progress::~Progress() {
  finish();
}

void Progress::update(std::int64_t done, const std::string& stage) {
  stage_ = stage;
  update(done);
}

void Progress::update(std::int64_t done) {
  if (!visible_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < showAfter_) return;
  if (done < total_ && now - lastDraw_ < std::chrono::milliseconds(100)) return;
  lastDraw_ = now;
  draw(done);
}

void Progress::draw(std::int64_t done) {
  const int percent = int(100 * std::min(done, total_) / total_);
  char line[512];
  if (stage_.empty())
    std::snprintf(line, sizeof line, "%s %3d%% (%lld/%lld)", label_.c_str(), percent,
                  static_cast<long long>(done), static_cast<long long>(total_));
  else
    std::snprintf(line, sizeof line, "%s: %s %3d%%", label_.c_str(), stage_.c_str(), percent);
  const std::size_t width = std::strlen(line);
  std::fprintf(stderr, "\r%s%*s", line, int(lastWidth_ > width ? lastWidth_ - width : 0), "");
  lastWidth_ = width;
  drawn_ = true;
  std::fflush(stderr);
}

void Progress::finish() {
  if (!visible_ || finished_) return;
  finished_ = true;
  if (!drawn_) return;  // finished before it was worth showing
  draw(total_);
  std::fputc('\n', stderr);
}

}  // namespace boldray
