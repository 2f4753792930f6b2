#pragma once
// What to do after a rejected recalibration: one sentence per reason, for the command line's table and JSON
// ("next_step") and for host applications that show the verdict to the people who run the cell. The sentences
// are the library's so that every front end says the same; docs/USER_GUIDE.md has a section per reason.

#include <string>

#include "recal/pipeline/recalibrator.hpp"

namespace recal {

/// The next step after a result rejected for `reason`, one sentence naming the flag or command that helps; empty
/// for RejectReason::kNone (accepted: nothing to do). Thread-safe.
std::string next_step(RejectReason reason);

}  // namespace recal
