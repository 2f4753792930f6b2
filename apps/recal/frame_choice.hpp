#pragma once
// Which frame of a recording a --frame style flag picks, for every subcommand that reads one frame.

#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "recal/io/recording.hpp"

namespace recal::cli {

/// Adds an integer option whose absence is kept apart from every value (a frame index may be given as -1 by
/// mistake; it must not mean "the default").
CLI::Option* add_frame_option(CLI::App& app, const std::string& name, std::optional<int>& frame,
                              const std::string& description);

/// `requested` when the recording has that frame; the first frame when nothing was requested. Throws recal::Error
/// (usage) naming the recording, the flag and the frames that exist when it has no such frame (a negative index
/// included), and (bad input) when the recording has no frames at all.
int chosen_frame(const RecordingReader& recording, const std::optional<int>& requested, const std::string& flag);

/// The indices as ranges for a message: "0-9", "0-4, 7, 9-12".
std::string frame_ranges(const std::vector<int>& indices);

}  // namespace recal::cli
