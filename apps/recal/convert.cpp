// recal convert IN OUT: a public dataset or an Azure Kinect recording to recording format v1.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/recording.hpp"

namespace recal::cli {
namespace {

struct ConvertOptions {
  std::string input, output, format = "auto", intrinsics;
  std::size_t max_frames = 0;  // 0 = all
  bool json = false;
};

// A converted recording knows its camera, but not where the camera is in the work cell unless the dataset had
// ground truth (the importer then writes the identity), nor where the bench is; recalibrate needs both. Said on
// stderr, so that the --json output stays one object.
void note_what_to_set(const std::string& output, const ImportResult& result) {
  const RecordingReader recording(output);
  const bool no_pose = result.frames_with_ground_truth == 0;
  const bool no_workspace = !recording.calibration().workspace_world;
  if (!no_pose && !no_workspace) return;
  std::string missing, flags;
  if (no_pose) {
    missing = "T_world_camera is the identity (the camera's pose in the cell is not known)";
    flags = " --translation X,Y,Z --roll-deg R --pitch-deg P --yaw-deg Y";
  }
  if (no_workspace) {
    missing += std::string(no_pose ? " and " : "") + "there is no workspace_world (the bench's box)";
    flags += " --workspace-min X,Y,Z --workspace-max X,Y,Z";
  }
  std::cerr << "[recal] note: " << output << "/calibration.json: " << missing << "; set "
            << (no_pose && no_workspace ? "them" : "it") << " with: recal calibration set " << output << flags
            << '\n';
}

int run_convert(const ConvertOptions& o) {
  ImportOptions options;
  options.format = dataset_format_from_string(o.format);
  if (o.max_frames > 0) options.max_frames = o.max_frames;
  if (!o.intrinsics.empty()) {
    options.intrinsics = read_intrinsics_file(o.intrinsics);
    options.intrinsics_file = o.intrinsics;
  }
  const ImportResult r = import_dataset(o.input, o.output, options);
  note_what_to_set(o.output, r);
  if (o.json) {
    print_json({{"input", o.input},
                {"output", o.output},
                {"format", to_string(r.format)},
                {"frames", r.frames},
                {"frames_with_ground_truth", r.frames_with_ground_truth},
                {"has_ir", r.has_ir},
                {"has_color", r.has_color},
                {"camera", intrinsics_to_json(r.camera)},
                {"notes", r.notes}});
    return kExitSuccess;
  }
  std::cout << "converted " << to_string(r.format) << " " << o.input << " -> " << o.output << ": " << r.frames
            << " frames, " << r.frames_with_ground_truth << " with ground truth, IR " << (r.has_ir ? "yes" : "no")
            << ", colour " << (r.has_color ? "yes" : "no") << "\n  camera: " << describe_camera(r.camera) << '\n';
  for (const std::string& note : r.notes) std::cout << "  note: " << note << '\n';
  return kExitSuccess;
}

}  // namespace

Command add_convert_command(CLI::App& parent) {
  auto options = std::make_shared<ConvertOptions>();
  Command command;
  command.app = parent.add_subcommand(
      "convert", "Convert a dataset to a recal recording (format v1): TUM RGB-D sequences and pairs, 7-Scenes / "
                 "3DMatch, Redwood / Open3D, Azure Kinect .mkv.\nThe recording's T_world_camera is the dataset's "
                 "first ground-truth pose, or the identity without one, and it has no workspace box: set them with "
                 "`recal calibration set` (a note on stderr says which).");
  command.app->add_option("input", options->input, "Dataset directory or .mkv file")->required();
  command.app->add_option("output", options->output, "New recording directory (must not exist, or be empty)")
      ->required();
  command.app->add_option("--format", options->format, "Input layout (default: told from the files)")
      ->check(CLI::IsMember({"auto", "tum", "tum-pair", "7scenes", "redwood", "azure-mkv"}));
  command.app->add_option("--max-frames", options->max_frames, "Import only the first N frames")
      ->check(CLI::PositiveNumber);
  command.app->add_option("--intrinsics", options->intrinsics,
                          "Camera model to use instead of the dataset's: iai_kinect2 calib_ir.yaml or a "
                          "calibration.json (must match the depth image size)");
  command.app->add_flag("--json", options->json, "Machine-readable output");
  command.run = [options] { return run_convert(*options); };
  return command;
}

}  // namespace recal::cli
