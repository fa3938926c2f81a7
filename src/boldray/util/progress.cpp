#include "boldray/util/progress.h"

#include <unistd.h>

#include <cstdio>

namespace boldray {

bool stderrIsTerminal() {
  return isatty(STDERR_FILENO) == 1;
}

Progress::Progress(std::string label, std::int64_t total)
    : label_(std::move(label)), total_(total > 0 ? total : 1), visible_(stderrIsTerminal()) {}

Progress::~Progress() {
  finish();
}

void Progress::update(std::int64_t done) {
  if (!visible_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - lastDraw_ < std::chrono::milliseconds(100)) return;
  lastDraw_ = now;
  std::fprintf(stderr, "\r%s %3d%% (%lld/%lld)", label_.c_str(), int(100 * done / total_),
               static_cast<long long>(done), static_cast<long long>(total_));
  std::fflush(stderr);
}

void Progress::finish() {
  if (!visible_ || finished_) return;
  lastDraw_ = {};
  update(total_);
  finished_ = true;
  std::fputc('\n', stderr);
}

}  // namespace boldray
