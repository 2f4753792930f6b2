// recal features: keypoints of one frame of a recording - count, lifted to 3D, timings, optionally drawn.

#include <iostream>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "frame_choice.hpp"
#include "recal/core/error.hpp"
#include "recal/features/cv_view.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/recording.hpp"

namespace recal::cli {
namespace {

struct FeaturesArgs {
  std::string recording;
  std::optional<int> frame;
  std::string detector = "orb";
  std::string image = "auto";
  bool json = false;
  std::string draw;
};

KeypointImage keypoint_image_from_string(const std::string& name) {
  if (name == "auto") return KeypointImage::kAuto;
  if (name == "ir") return KeypointImage::kIr;
  if (name == "color") return KeypointImage::kColor;
  throw Error("--image must be auto, ir or color, not '" + name + "'", ErrorKind::kUsage);
}

// Lifted keypoints green, the others red (the reason is in the counts), on the 8-bit image they were found in.
void draw_keypoints(const std::string& file, const KeypointFrame& frame) {
  cv::Mat canvas;
  cv::cvtColor(frame.image8, canvas, cv::COLOR_GRAY2BGR);
  cv::drawKeypoints(canvas, frame.unlifted, canvas, cv::Scalar(0, 0, 255), cv::DrawMatchesFlags::DRAW_OVER_OUTIMG);
  cv::drawKeypoints(canvas, frame.features.keypoints, canvas, cv::Scalar(0, 200, 0),
                    cv::DrawMatchesFlags::DRAW_OVER_OUTIMG | cv::DrawMatchesFlags::DRAW_RICH_KEYPOINTS);
  ColorImage out(canvas.cols, canvas.rows);
  cv::Mat rgb = cv_view(out);
  cv::cvtColor(canvas, rgb, cv::COLOR_BGR2RGB);
  write_color_png(file, out);
}

}  // namespace

Command add_features_command(CLI::App& parent) {
  auto args = std::make_shared<FeaturesArgs>();
  Command command;
  command.app = parent.add_subcommand("features", "Detect keypoints in one frame and lift them to 3D");
  CLI::App* app = command.app;
  app->add_option("--recording", args->recording, "Recording directory (format v1)")->required();
  add_frame_option(*app, "--frame", args->frame, "Frame index (default: the first frame)");
  app->add_option("--detector", args->detector,
                  "Detector spec: harris, fast, sift, surf, orb, brisk, akaze, kaze, e.g. 'fast+brief:bits=512'")
      ->capture_default_str();
  app->add_option("--image", args->image, "Image the keypoints come from: auto (IR, else colour), ir, color")
      ->capture_default_str();
  app->add_flag("--json", args->json, "Print the result as JSON");
  app->add_option("--draw", args->draw, "Write a PNG with the keypoints (green: lifted to 3D, red: not)");
  command.run = [args] {
    const RecordingReader recording(args->recording);
    const int index = chosen_frame(recording, args->frame, "--frame");
    KeypointRegistrationOptions options;
    options.features = parse_feature_config(args->detector);
    options.image = keypoint_image_from_string(args->image);
    const KeypointRegistration registration(options);
    const Frame frame = recording.read_frame(index);
    const KeypointFrame keypoints = registration.prepare(frame, recording.calibration());
    const LiftedKeypoints& lift = keypoints.lift_report;
    const std::string image = options.image == KeypointImage::kColor || (options.image == KeypointImage::kAuto && !frame.ir)
                                  ? "color"
                                  : "ir";
    if (!args->draw.empty()) draw_keypoints(args->draw, keypoints);
    if (args->json) {
      nlohmann::json out;
      out["detector"] = options.features.spec();
      out["frame"] = index;
      out["image"] = image;
      out["keypoints"] = keypoints.detected;
      out["lifted"] = keypoints.points.size();
      out["rejected"] = {{"too_few_depths", lift.too_few_depths},
                         {"discontinuity", lift.discontinuities},
                         {"outside", lift.outside}};
      out["descriptor"] = {{"kind", keypoints.features.kind == DescriptorKind::kBinary ? "binary" : "float"},
                           {"size", keypoints.features.descriptors.cols}};
      out["timings_ms"] = {{"tone_map", keypoints.timings.tone_map_ms},
                           {"detect", keypoints.timings.detect_ms},
                           {"describe", keypoints.timings.describe_ms},
                           {"lift", keypoints.lift_ms}};
      if (!args->draw.empty()) out["drawing"] = args->draw;
      print_json(out);
    } else {
      std::cout << "detector   " << options.features.spec() << "\n"
                << "frame      " << index << " (" << image << " image)\n"
                << "keypoints  " << keypoints.detected << "\n"
                << "lifted     " << keypoints.points.size() << " (rejected: " << lift.too_few_depths
                << " too few depths, " << lift.discontinuities << " on a depth discontinuity, " << lift.outside
                << " outside)\n"
                << "times [ms] tone map " << keypoints.timings.tone_map_ms << ", detect " << keypoints.timings.detect_ms
                << ", describe " << keypoints.timings.describe_ms << ", lift " << keypoints.lift_ms << "\n";
      if (!args->draw.empty()) std::cout << "drawing    " << args->draw << "\n";
    }
    return kExitSuccess;
  };
  return command;
}

}  // namespace recal::cli
