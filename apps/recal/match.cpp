// recal match: the pose of a current frame relative to a reference frame from IR keypoints lifted to 3D (the coarse
// stage of recalibration): matched count, RANSAC inliers, T_reference_current.

#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "frame_choice.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/recording.hpp"

namespace recal::cli {
namespace {

struct MatchArgs {
  std::string reference, current;
  std::optional<int> reference_frame, current_frame;
  std::string detector = "orb";
  std::string source = "matches";
  std::string matcher = "bf";
  double ratio = 0.8;
  double noise_scale = 3.0;
  std::uint64_t seed = 1;
  bool json = false;
};

// The ground-truth motion when both frames have a truth in one world frame (the same recording, or simulator runs
// of one scene): T_reference_current = T_world_reference^-1 T_world_current.
std::optional<Eigen::Isometry3d> truth_of(const RecordingReader& reference, int reference_frame,
                                          const RecordingReader& current, int current_frame) {
  const std::optional<GroundTruth> a = reference.ground_truth(), b = current.ground_truth();
  if (!a || !b) return std::nullopt;
  const FrameTruth* ta = a->find(reference_frame);
  const FrameTruth* tb = b->find(current_frame);
  if (!ta || !tb) return std::nullopt;
  return ta->T_world_camera.inverse() * tb->T_world_camera;
}

}  // namespace

Command add_match_command(CLI::App& parent) {
  auto args = std::make_shared<MatchArgs>();
  Command command;
  command.app = parent.add_subcommand(
      "match", "Estimate T_reference_current from keypoints lifted to 3D (descriptor matches or flow tracks + RANSAC)");
  CLI::App* app = command.app;
  app->add_option("--reference", args->reference, "Recording with the reference frame")->required();
  app->add_option("--current", args->current, "Recording with the current frame (may be the reference recording)")
      ->required();
  add_frame_option(*app, "--reference-frame", args->reference_frame, "Reference frame index (default: the first)");
  add_frame_option(*app, "--current-frame", args->current_frame,
                   "Current frame index (default: the first; the second when both recordings are one)");
  app->add_option("--detector", args->detector, "Detector spec (see `recal features --help`)")->capture_default_str();
  app->add_option("--source", args->source, "Correspondences: matches (descriptors) or flow (Lucas-Kanade tracks)")
      ->capture_default_str();
  app->add_option("--matcher", args->matcher, "Descriptor matcher: bf or flann")->capture_default_str();
  app->add_option("--ratio", args->ratio, "Lowe ratio test threshold (outside (0, 1): off)")->capture_default_str();
  app->add_option("--noise-scale", args->noise_scale, "RANSAC inlier threshold in depth-noise standard deviations")
      ->capture_default_str();
  app->add_option("--seed", args->seed, "RANSAC seed")->capture_default_str();
  app->add_flag("--json", args->json, "Print the result as JSON");
  command.run = [args] {
    const RecordingReader reference(args->reference);
    const RecordingReader current(args->current);
    const int reference_frame = chosen_frame(reference, args->reference_frame, "--reference-frame");
    std::optional<int> requested_current = args->current_frame;
    if (!requested_current && current.frame_count() > 1 &&
        std::filesystem::equivalent(reference.directory(), current.directory())) {
      requested_current = current.frame_indices()[1];
    }
    const int current_frame = chosen_frame(current, requested_current, "--current-frame");
    KeypointRegistrationOptions options;
    options.features = parse_feature_config(args->detector);
    options.source = correspondence_source_from_string(args->source);
    options.matching.matcher = matcher_type_from_string(args->matcher);
    options.matching.ratio = args->ratio;
    options.noise_scale = args->noise_scale;
    options.ransac.seed = args->seed;
    const KeypointRegistration registration(options);
    const KeypointFrame prepared = registration.prepare(reference.read_frame(reference_frame), reference.calibration());
    const KeypointRegistrationResult result =
        registration.estimate(prepared, current.read_frame(current_frame), current.calibration());
    const std::optional<Eigen::Isometry3d> truth = truth_of(reference, reference_frame, current, current_frame);

    if (args->json) {
      nlohmann::json out;
      out["status"] = to_string(result.status);
      out["detector"] = options.features.spec();
      out["source"] = to_string(options.source);
      out["reference"] = args->reference;
      out["reference_frame"] = reference_frame;
      out["current"] = args->current;
      out["current_frame"] = current_frame;
      out["reference_keypoints"] = result.reference_keypoints;
      out["current_keypoints"] = result.current_keypoints;
      out["matched"] = result.matched;
      out["inliers"] = result.inlier_count();
      out["inlier_threshold_m"] = result.inlier_threshold_m;
      out["inlier_rmse_m"] = result.inlier_rmse_m;
      out["ransac_iterations"] = result.ransac_iterations;
      if (result.ok()) out["T_reference_current"] = pose_to_json(result.T_reference_current);
      if (truth && result.ok()) {
        out["truth"] = {{"T_reference_current", pose_to_json(*truth)},
                        {"translation_error_m", translation_distance_m(result.T_reference_current, *truth)},
                        {"rotation_error_deg", rad_to_deg(rotation_distance_rad(result.T_reference_current, *truth))}};
      }
      const KeypointRegistrationTimings& t = result.timings;
      out["timings_ms"] = {{"tone_map", t.tone_map_ms}, {"detect", t.detect_ms},     {"describe", t.describe_ms},
                           {"lift", t.lift_ms},         {"correspond", t.correspond_ms}, {"ransac", t.ransac_ms},
                           {"refine", t.refine_ms},     {"total", t.total_ms}};
      print_json(out);
    } else {
      std::cout << "status     " << to_string(result.status) << "\n"
                << "detector   " << options.features.spec() << " (" << to_string(options.source) << ")\n"
                << "keypoints  reference " << result.reference_keypoints << ", current " << result.current_keypoints
                << " (lifted to 3D)\n"
                << "matched    " << result.matched << "\n"
                << "inliers    " << result.inlier_count() << " (threshold " << result.inlier_threshold_m * 1000
                << " mm, rmse " << result.inlier_rmse_m * 1000 << " mm)\n";
      if (result.ok()) {
        std::cout << "T_reference_current\n" << std::fixed << std::setprecision(6);
        const Eigen::Matrix4d M = result.T_reference_current.matrix();
        for (int r = 0; r < 4; ++r) {
          std::cout << "  " << M(r, 0) << " " << M(r, 1) << " " << M(r, 2) << " " << M(r, 3) << "\n";
        }
        std::cout << std::defaultfloat << "motion     " << rad_to_deg(rotation_angle_rad(result.T_reference_current))
                  << " deg, " << result.T_reference_current.translation().norm() * 1000 << " mm\n";
        if (truth) {
          std::cout << "vs truth   " << rad_to_deg(rotation_distance_rad(result.T_reference_current, *truth))
                    << " deg, " << translation_distance_m(result.T_reference_current, *truth) * 1000 << " mm\n";
        }
      }
      std::cout << "time       " << result.timings.total_ms << " ms\n";
    }
    return result.ok() ? kExitSuccess : kExitRejected;
  };
  return command;
}

}  // namespace recal::cli
