// The CLI's defaults are the library's: a flag left out means what a default-constructed setting means, and the
// names a flag accepts are the library's own (issue 19: one source of truth for defaults and names).

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include "pipeline_options.hpp"
#include "recal/core/error.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/pipeline/reference_recording.hpp"
#include "recal/registration/robust_kernel.hpp"
#include "register_options.hpp"

namespace recal::cli {
namespace {

TEST(CliDefaults, RecalibrateFlagsLeftOutGiveTheLibrarysRecalibrationOptions) {
  const PipelineOptions flags;
  const RecalibrationOptions library;
  const RecalibrationOptions cli = recalibration_options(flags, Calibration{});
  EXPECT_EQ(cli.mode, library.mode);
  EXPECT_EQ(cli.method, library.method);
  EXPECT_EQ(cli.use_keypoints, library.use_keypoints);
  EXPECT_EQ(cli.num_threads, library.num_threads);
  EXPECT_FALSE(cli.verdict.tolerance.has_value());
  EXPECT_EQ(cli.verdict.tolerance.has_value(), library.verdict.tolerance.has_value());
  EXPECT_FALSE(cli.initial_T_reference_current.has_value());
  EXPECT_FALSE(cli.gravity_current.has_value());
  EXPECT_EQ(flags.reference_frames, kDefaultReferenceFrames);
}

TEST(CliDefaults, RecalibrateFlagsLeftOutGiveTheLibrarysReferenceOptions) {
  const PipelineOptions flags;
  const ReferenceOptions library;
  const ReferenceOptions cli = reference_options(flags, Calibration{});
  EXPECT_EQ(cli.keypoints.features.spec(), library.keypoints.features.spec());
  EXPECT_EQ(cli.prepare_keypoints, library.prepare_keypoints);
  EXPECT_EQ(cli.detector_from_calibration, library.detector_from_calibration);
  EXPECT_EQ(cli.num_threads, library.num_threads);
  ASSERT_EQ(cli.fallback_detectors.size(), library.fallback_detectors.size());
  // A calibration that names a detector: the CLI takes it, as the library does.
  Calibration named;
  named.keypoint_detector = "orb:max=500";
  EXPECT_EQ(reference_options(flags, named).keypoints.features.spec(), parse_feature_config("orb:max=500").spec());
}

TEST(CliDefaults, RegisterFlagsLeftOutGiveTheLibrarysRegistrationSettings) {
  const RegisterOptions flags;
  const RegistrationSettings library;
  EXPECT_EQ(parse_registration_method(flags.method), library.method);
  EXPECT_EQ(parse_association_kind(flags.association), library.association);
  EXPECT_EQ(flags.max_distance_m, library.max_correspondence_distance_m);
  EXPECT_EQ(flags.max_iterations, library.criteria.max_iterations);
  EXPECT_EQ(flags.translation_epsilon_m, library.criteria.translation_epsilon_m);
  EXPECT_EQ(flags.rotation_epsilon_deg, library.criteria.rotation_epsilon_deg);
  EXPECT_EQ(flags.mutual, library.mutual);
  EXPECT_EQ(flags.threads, library.num_threads);
  EXPECT_EQ(flags.voxel_m > 0, !library.schedule.empty());
  EXPECT_EQ(make_robust_kernel(flags.kernel), nullptr);  // no kernel, as the library's empty one
  EXPECT_TRUE(library.kernel.empty());
  ASSERT_EQ(flags.ndt_resolutions_m.size(), 1u);
  EXPECT_EQ(flags.ndt_resolutions_m.front(), library.ndt.resolution_m);
  EXPECT_EQ(flags.ndt_min_points, library.ndt.min_points_per_voxel);
  EXPECT_EQ(flags.ndt_step_m, library.ndt.step_size_m);
  // The command's own choices, each explained where it is made (register_options.hpp).
  EXPECT_FALSE(library.criteria.step_epsilon_sigma.has_value());
  EXPECT_EQ(flags.step_epsilon_sigma, 0.1);
  EXPECT_EQ(flags.kernel_scale, "adaptive");
}

TEST(CliDefaults, EveryNameAFlagAcceptsIsOneTheLibraryParses) {
  for (const std::string& name : registration_method_names()) {
    EXPECT_EQ(to_string(parse_registration_method(name)), name);
  }
  for (const std::string& name : motion_mode_names()) EXPECT_EQ(to_string(parse_motion_mode(name)), name);
  for (const std::string& name : association_kind_names()) EXPECT_EQ(to_string(parse_association_kind(name)), name);
  for (const std::string& name : robust_kernel_names()) EXPECT_NO_THROW(make_robust_kernel(name)) << name;
  EXPECT_THROW(parse_registration_method("nicpp"), Error);
  EXPECT_THROW(parse_motion_mode("camera"), Error);

  // The recalibrate flags accept exactly these names.
  CLI::App app;
  PipelineOptions flags;
  add_pipeline_options(app, flags);
  // CLI11 takes the arguments of a vector last first.
  EXPECT_NO_THROW(
      app.parse(std::vector<std::string>{"bench-moved", "--mode", "symmetric", "--method", "x", "--reference"}));
  EXPECT_EQ(flags.method, "symmetric");
  EXPECT_EQ(flags.mode, "bench-moved");
  CLI::App strict;
  PipelineOptions other;
  add_pipeline_options(strict, other);
  EXPECT_THROW(strict.parse(std::vector<std::string>{"nicpp", "--method", "x", "--reference"}), CLI::ParseError);
}

}  // namespace
}  // namespace recal::cli
