#pragma once
// A task's events, as BIDS `events.tsv` gives them or as a block design: what the model's task
// regressors are made of.

#include <cstdint>
#include <string>
#include <vector>

#include "boldray/util/error.h"

namespace boldray::model {

struct Event {
  double onsetSeconds = 0;
  double durationSeconds = 0;
  double amplitude = 1;  ///< the `modulation` column where there is one
  std::string trialType;
  int line = 0;  ///< of the file (0: not from a file)
  bool operator==(const Event&) const = default;
};

/// The trial type of events that have none (a file without `trial_type`, a block design).
inline constexpr const char* kDefaultTrialType = "task";

/// The events of a BIDS events.tsv: columns `onset` and `duration` (seconds; a duration of
/// `n/a` is 0), optional `trial_type` (absent or `n/a`: "task") and `modulation` (the event's
/// amplitude; `n/a`: 1). Rows are kept in the file's order; others columns are ignored. Throws an
/// Error naming the file, the line and the column on a missing column or a value that is not a
/// number.
std::vector<Event> readEventsTsv(const std::string& path);

/// The events of a block design: `taskSeconds` of task after every `restSeconds` of rest, from
/// `offsetSeconds` (rest first), for `runSeconds`.
std::vector<Event> blockEvents(double restSeconds, double taskSeconds, double offsetSeconds,
                               double runSeconds);

/// The trial types of `events`, sorted (the design's task columns come in this order, as
/// nilearn's do).
std::vector<std::string> trialTypes(const std::vector<Event>& events);

/// A warning for each event that starts after the run's end (`runSeconds`), naming its line:
/// they cannot be in the model.
void warnEventsPastTheEnd(const std::vector<Event>& events, double runSeconds,
                          const std::string& source, Warnings& warnings);

}  // namespace boldray::model
