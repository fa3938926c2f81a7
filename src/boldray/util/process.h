#pragma once
// Running another program (ffmpeg for movies, `boldray batch` under mpirun for its bench).

#include <string>
#include <vector>

namespace boldray {

/// Runs `argv[0]` (looked up on PATH) with `argv` and waits for it; no shell, so paths need no
/// quoting. `quiet` sends its output and errors to /dev/null. Returns its exit status (128 when
/// a signal ended it); throws an Error when it cannot be started.
int runProgram(const std::vector<std::string>& argv, bool quiet = false);

}  // namespace boldray
