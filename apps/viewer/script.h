#pragma once
// `boldray view --script FILE`: a list of viewer actions, one per line, run in order once the
// viewer has settled after each (nothing loading, the newest full-resolution frame on screen).
// It drives the real window for tests and for reproducible screenshots. The verbs, their
// arguments and what each does are one table, scriptVerbs() (controller.cpp); `#` starts a
// comment.

#include <cstddef>
#include <string>
#include <vector>

namespace boldray::viewer {

class ViewerController;

struct ScriptCommand {
  std::string verb;
  std::vector<std::string> args;
  int line = 0;
};

/// One verb of the script: its arguments (fewest, most), a usage line and what it does.
struct ScriptVerb {
  const char* name;
  std::size_t fewest, most;
  const char* usage;
  void (*run)(ViewerController& controller, const ScriptCommand& command);
};

/// Every verb a script may use (defined beside the controller that runs them).
const std::vector<ScriptVerb>& scriptVerbs();

/// The verb named `name`, or null.
const ScriptVerb* findScriptVerb(const std::string& name);

/// Reads and checks a script; throws an Error naming the line on an unknown verb or a wrong
/// number of arguments.
std::vector<ScriptCommand> parseScript(const std::string& path);

/// Parses a number argument of `command`; throws an Error naming the line when it is not one.
double numberArg(const ScriptCommand& command, std::size_t index);

}  // namespace boldray::viewer
