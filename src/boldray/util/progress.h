#pragma once
// Progress on stderr for long operations, shown only when stderr is a terminal so that logs
// and CI output stay clean.

#include <chrono>
#include <cstdint>
#include <string>

namespace boldray {

/// A one-line progress bar: "label  42% (n/total)", redrawn in place at most 10 times a second.
class Progress {
 public:
  Progress(std::string label, std::int64_t total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Sets the number of finished units; cheap to call often.
  void update(std::int64_t done);
  /// Ends the line (also done by the destructor).
  void finish();

 private:
  std::string label_;
  std::int64_t total_;
  bool visible_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point lastDraw_{};
};

/// True when stderr is an interactive terminal.
bool stderrIsTerminal();

}  // namespace boldray
