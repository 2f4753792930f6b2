// recal register: clouds with nothing to register, non-finite points, damaged initial guesses and recordings.
#include <limits>

#include "bad_input.hpp"
#include "cli/cli_expect.hpp"
#include "input_fixtures.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "support/test_data.hpp"

namespace recal::testing {
namespace {

namespace fs = std::filesystem;

/// A binary PCD of `cloud` (unorganized: non-finite points are dropped by the reader).
std::string pcd_of(const PointCloud& cloud) { return format_pcd(cloud, PcdEncoding::kBinary); }

PointCloud cloud_of(std::initializer_list<Eigen::Vector3f> points) {
  PointCloud c;
  for (const Eigen::Vector3f& p : points) c.push_back(p);
  return c;
}

/// `recal register --source SOURCE --target TARGET`, SOURCE holding `source` and TARGET the fixture cloud.
BadInputCase register_source(std::string name, std::function<std::string()> source, std::string problem,
                             std::string extra = "") {
  return {std::move(name), [=](const fs::path& dir) {
            const fs::path file = dir / "source.pcd", target = dir / "target.pcd";
            write_file(file, source());
            write_file(target, pcd_bytes());
            return CliCall{"register --source " + quoted(file) + " --target " + quoted(target) + extra, file.string(),
                           problem};
          }};
}

/// `recal register ... --init FILE` where FILE holds `text`.
BadInputCase register_init(std::string name, std::string text, std::string problem) {
  return {std::move(name), [=](const fs::path& dir) {
            const fs::path cloud = dir / "cloud.pcd", init = dir / "init.json";
            write_file(cloud, pcd_bytes());
            write_file(init, text);
            return CliCall{"register --source " + quoted(cloud) + " --target " + quoted(cloud) + " --init " +
                               quoted(init),
                           init.string(), problem};
          }};
}

/// `recal register --association projective --calibration FILE` of an unorganized cloud onto itself, FILE holding
/// `calibration`; the message names `file` (cloud.pcd or calibration.json).
BadInputCase register_projective(std::string name, std::string calibration, std::string file, std::string problem) {
  return {std::move(name), [=](const fs::path& dir) {
            write_file(dir / "cloud.pcd", pcd_bytes());
            write_file(dir / "calibration.json", calibration);
            return CliCall{"register --source " + quoted(dir / "cloud.pcd") + " --target " + quoted(dir / "cloud.pcd") +
                               " --association projective --calibration " + quoted(dir / "calibration.json"),
                           (dir / file).string(), problem};
          }};
}

}  // namespace

std::vector<BadInputCase> register_bad_inputs() {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  return {
      {"register_source_missing",
       [](const fs::path& dir) {
         write_file(dir / "target.pcd", pcd_bytes());
         return CliCall{"register --source " + quoted(dir / "absent.pcd") + " --target " + quoted(dir / "target.pcd"),
                        (dir / "absent.pcd").string(), "does not exist"};
       }},
      {"register_target_directory_not_a_recording",
       [](const fs::path& dir) {
         write_file(dir / "source.pcd", pcd_bytes());
         fs::create_directories(dir / "empty");
         return CliCall{"register --source " + quoted(dir / "source.pcd") + " --target " + quoted(dir / "empty"),
                        (dir / "empty").string(), "not a recording"};
       }},
      register_source("register_empty_source", [] { return pcd_of(PointCloud{}); }, "the cloud has no valid points"),
      register_source("register_nan_points_only", [=] { return pcd_of(cloud_of({{nan, 0, 1}, {0, nan, 1}})); },
                      "the cloud has no valid points"),
      register_source("register_infinite_points_only", [=] { return pcd_of(cloud_of({{inf, 0, 1}, {0, 0, -inf}})); },
                      "the cloud has no valid points"),
      // One point is a valid cloud, but no pose can come of it: the result is rejected, and says why.
      {"register_single_point_source",
       [](const fs::path& dir) {
         const fs::path file = dir / "source.pcd", target = dir / "target.pcd";
         write_file(file, pcd_of(cloud_of({{0.01f, 0.02f, 1.0f}})));
         write_file(target, pcd_bytes());
         CliCall call{"register --json --source " + quoted(file) + " --target " + quoted(target), file.string(),
                      "\"status\": \"too_few_correspondences\"", 1};
         call.result_on_stdout = true;
         return call;
       }},
      {"register_recording_all_invalid_depth",
       [](const fs::path& dir) {
         const fs::path recording = write_fixture_recording(dir / "rec");
         write_png16(recording / "depth" / "000000.png", DepthImage(kFixtureWidth, kFixtureHeight, 0));
         write_file(dir / "target.pcd", pcd_bytes());
         return CliCall{"register --source " + quoted(recording) + " --target " + quoted(dir / "target.pcd"),
                        recording.string(), "frame 0 has no valid depth"};
       }},
      {"register_frame_index_of_a_file",
       [](const fs::path& dir) {
         write_file(dir / "cloud.pcd", pcd_bytes());
         return CliCall{"register --source " + quoted(dir / "cloud.pcd") + " --source-frame 1 --target " +
                            quoted(dir / "cloud.pcd"),
                        (dir / "cloud.pcd").string(), "not a recording directory"};
       }},
      register_init("register_init_not_sixteen_numbers", "1 0 0 0\n0 1 0 0\n0 0 1\n", "16 numbers"),
      register_init("register_init_non_rigid", "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "rigid"),
      register_init("register_init_nan", "[[1,0,0,NaN],[0,1,0,0],[0,0,1,0],[0,0,0,1]]", "16 numbers"),
      {"register_init_missing",
       [](const fs::path& dir) {
         write_file(dir / "cloud.pcd", pcd_bytes());
         return CliCall{"register --source " + quoted(dir / "cloud.pcd") + " --target " + quoted(dir / "cloud.pcd") +
                            " --init " + quoted(dir / "absent.json"),
                        (dir / "absent.json").string(), "cannot read the initial guess"};
       }},
      register_projective("register_projective_unorganized_target", calibration_text(), "cloud.pcd",
                          "needs an organized target"),
      register_projective("register_projective_calibration_nan",
                          replaced(calibration_text(), "\"fx\": 20", "\"fx\": NaN"), "calibration.json",
                          "not valid JSON"),
  };
}

}  // namespace recal::testing
