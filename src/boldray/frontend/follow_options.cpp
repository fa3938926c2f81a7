// The live run's options as command-line words: `render --follow`, `view --follow`.

#include <CLI/CLI.hpp>

#include "boldray/engine/live_run.h"
#include "boldray/frontend/command_line.h"

namespace boldray::frontend {

void addFollowOptions(CLI::App& cmd, engine::FollowOptions& o) {
  auto* follow = cmd.add_option(
      "--follow", o.dir,
      "Follow a run while it is acquired: one NIfTI file per volume appearing in DIR (as "
      "real-time exports and dcm2niix write them; taken in name order once complete), or the "
      "volumes of a 4D .nii whose file grows; each realigned and added to a live model of the "
      "run so far (with --events or --blocks; see docs/live.md)");
  cmd.add_option("--follow-timeout", o.timeoutSeconds,
                 "--follow: the run ends when no volume arrives for this many seconds (default 30)")
      ->check(CLI::Range(0.01, 86400.0))
      ->needs(follow);
  cmd.add_option_function<std::string>(
         "--realign-to",
         [&o](const std::string& value) {
           if (value == "off") {
             o.realignTo = -1;
             return;
           }
           try {
             std::size_t used = 0;
             const int n = std::stoi(value, &used);
             if (used == value.size() && n >= 0) {
               o.realignTo = n;
               return;
             }
           } catch (const std::exception&) {
           }
           throw CLI::ValidationError("--realign-to",
                                      "'" + value + "': give a volume (0, 1, …) or off");
         },
         "--follow: the volume the others are realigned to (default 0, the first; off: none)")
      ->needs(follow);
  cmd.add_option("--fd-limit", o.fdLimitMm,
                 "--follow: a volume whose framewise displacement (Power 2012) passes this many "
                 "mm is flagged (default 0.5)")
      ->check(CLI::Range(0.0, 100.0))
      ->needs(follow);
  cmd.add_flag("--censor", o.censor,
               "--follow: leave the flagged volumes out of the live model (their frames stay in "
               "its design)")
      ->needs(follow);
  cmd.add_flag("--motion-confounds", o.motionConfounds,
               "--follow: the six realignment parameters as the live model's confounds")
      ->needs(follow);
  cmd.add_option("--ar-every", o.arEvery,
                 "--follow with --noise-model ar1: refit the AR(1) coefficients every this many "
                 "volumes, using the last ones between (default 10)")
      ->check(CLI::Range(1, 100000))
      ->needs(follow);
}

}  // namespace boldray::frontend
