#include "recal/sim/scenario_writer.hpp"

#include "recal/core/error.hpp"
#include "recal/io/atomic_file.hpp"
#include "recal/io/recording.hpp"

namespace recal::sim {

void write_recording(const SimulatedRecording& recording, const std::filesystem::path& directory,
                     const nlohmann::json& scenario) {
  RecordingWriter writer(directory, recording.calibration);
  GroundTruth truth = recording.ground_truth(scenario);
  for (std::size_t k = 0; k < recording.frames.size(); ++k) {
    const SimulatedFrame& f = recording.frames[k];
    writer.write_frame(f.frame);
    truth.frames[k].people_mask = writer.write_mask(f.frame.index, f.people_mask);
  }
  writer.write_ground_truth(truth);
}

void write_scenario(const ScenarioResult& result, const std::filesystem::path& directory) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) throw Error(directory.string(), "cannot create directory: " + error.message(), ErrorKind::kRuntime);
  write_recording(result.reference, directory / "reference", result.settings);
  write_recording(result.current, directory / "current", result.settings);
  write_file_atomically(directory / "scenario.json", result.settings.dump(2) + "\n");
}

void write_sequence(const ScenarioResult& result, const std::filesystem::path& directory) {
  nlohmann::json settings = result.settings;
  settings["change_at_frame"] = result.reference.frames.size();
  write_recording(as_sequence(result), directory, settings);
}

}  // namespace recal::sim
