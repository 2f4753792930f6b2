#include "frame_choice.hpp"

#include <algorithm>

#include "recal/core/error.hpp"

namespace recal::cli {

CLI::Option* add_frame_option(CLI::App& app, const std::string& name, std::optional<int>& frame,
                              const std::string& description) {
  return app.add_option_function<int>(name, [&frame](const int& value) { frame = value; }, description);
}

int chosen_frame(const RecordingReader& recording, const std::optional<int>& requested, const std::string& flag) {
  const std::vector<int>& indices = recording.frame_indices();
  if (indices.empty()) throw Error(recording.directory().string(), "the recording has no frames");
  if (!requested) return indices.front();
  if (!std::binary_search(indices.begin(), indices.end(), *requested)) {
    throw Error(recording.directory().string(), "the recording has no frame " + std::to_string(*requested) + " (" +
                                                    flag + "); its frames are " + frame_ranges(indices),
                ErrorKind::kUsage);
  }
  return *requested;
}

std::string frame_ranges(const std::vector<int>& indices) {
  std::string text;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    text += (text.empty() ? "" : ", ") + std::to_string(indices[i]);
    if (j > i) text += "-" + std::to_string(indices[j]);
    i = j + 1;
  }
  return text;
}

}  // namespace recal::cli
