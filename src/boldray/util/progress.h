#pragma once
// Progress on stderr for long operations, shown only when stderr is a terminal so that logs
// and CI output stay clean.

#include <chrono>
#include <cstdint>
#include <string>

namespace boldray {

/// A one-line progress bar: "label  42% (n/total)", or "label: stage  42%", redrawn in place at
/// most 10 times a second; with `showAfterSeconds`, drawn only once that long has passed (a
/// quick job prints nothing).
class Progress {
 public:
  Progress(std::string label, std::int64_t total, double showAfterSeconds = 0);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Sets the number of finished units; cheap to call often.
  void update(std::int64_t done);
  /// The same, naming the stage now running (shown instead of the counts).
  void update(std::int64_t done, const std::string& stage);
  /// Ends the line (also done by the destructor).
  void finish();

 private:
  void draw(std::int64_t done);
  std::string label_, stage_;
  std::int64_t total_;
  bool visible_;
  bool finished_ = false;
  bool drawn_ = false;
  std::size_t lastWidth_ = 0;  // of the line last drawn, to blank a longer one
  std::chrono::steady_clock::time_point start_, lastDraw_{};
  std::chrono::duration<double> showAfter_;
};

/// True when stderr is an interactive terminal.
bool stderrIsTerminal();

}  // namespace boldray
