#include <gtest/gtest.h>

#include <functional>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/calibration_io.hpp"
#include "error_message.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

using nlohmann::json;

using testing::error_of;

Calibration full_calibration() {
  Calibration c;
  c.camera = Intrinsics::kinect_v2();
  c.camera.distortion.k4 = 0.01;
  c.depth_scale_m = 0.001;
  c.invalid_depth_values = {0, 65526, 65535};
  c.depth_range_m = std::make_pair(0.5, 4.5);
  c.T_world_camera = make_pose_rpy(0.3, -2.1, 1.2, Eigen::Vector3d(0.1, -1.234567890123, 2.5));
  c.workspace_world = AlignedBox{Eigen::Vector3d(-0.8, -0.4, -0.05), Eigen::Vector3d(0.8, 0.4, 0.5)};
  c.keypoint_detector = "orb";
  c.parent_frame = "robot/base_link";
  c.child_frame = "kinect2_ir_optical_frame";
  return c;
}

void expect_same(const Calibration& a, const Calibration& b) {
  EXPECT_EQ(a.camera, b.camera);
  EXPECT_EQ(a.depth_scale_m, b.depth_scale_m);
  EXPECT_EQ(a.invalid_depth_values, b.invalid_depth_values);
  EXPECT_EQ(a.depth_range_m, b.depth_range_m);
  EXPECT_EQ(a.T_world_camera.matrix(), b.T_world_camera.matrix());  // bit for bit
  ASSERT_EQ(a.workspace_world.has_value(), b.workspace_world.has_value());
  if (a.workspace_world) {
    EXPECT_EQ(a.workspace_world->min, b.workspace_world->min);
    EXPECT_EQ(a.workspace_world->max, b.workspace_world->max);
  }
  EXPECT_EQ(a.keypoint_detector, b.keypoint_detector);
  EXPECT_EQ(a.parent_frame, b.parent_frame);
  EXPECT_EQ(a.child_frame, b.child_frame);
}

TEST(CalibrationIo, RoundTripsEveryFieldExactly) {
  testing::TempDir dir;
  const Calibration c = full_calibration();
  write_calibration(dir / "calibration.json", c);
  expect_same(c, read_calibration(dir / "calibration.json"));
  // Without the optional fields.
  Calibration minimal;
  minimal.camera = Intrinsics::kinect_v2();
  write_calibration(dir / "calibration.json", minimal);
  const Calibration back = read_calibration(dir / "calibration.json");
  expect_same(minimal, back);
  EXPECT_FALSE(back.depth_range_m);
  EXPECT_FALSE(back.workspace_world);
  EXPECT_FALSE(back.parent_frame);
}

// Robotics stacks name the two frames of T_world_camera; without names the documented defaults stand, and a file
// without them is written without them.
TEST(CalibrationIo, FrameNamesAreOptionalWithDocumentedDefaults) {
  Calibration c;
  c.camera = Intrinsics::kinect_v2();
  EXPECT_EQ(c.parent_frame_name(), "world");
  EXPECT_EQ(c.child_frame_name(), "camera_depth_optical_frame");
  EXPECT_FALSE(calibration_to_json(c).contains("parent_frame"));
  EXPECT_FALSE(calibration_to_json(c).contains("child_frame"));
  c.child_frame = "cell/camera_optical";
  const Calibration back = calibration_from_json(calibration_to_json(c), "calibration.json");
  EXPECT_EQ(back.parent_frame_name(), "world");
  EXPECT_EQ(back.child_frame_name(), "cell/camera_optical");
  for (const char* good : {"world", "_x", "a/b/c2", "base_link"}) EXPECT_TRUE(is_frame_name(good)) << good;
  for (const char* bad : {"", "/world", "world/", "a//b", "2cam", "cam era", "cam\"", "cam-1", "<cam>"}) {
    EXPECT_FALSE(is_frame_name(bad)) << bad;
  }
}

TEST(CalibrationIo, ReadsTheExampleOfTheDesign) {
  const json j = json::parse(R"({
    "format": "recal-calibration/1",
    "camera": { "model": "pinhole", "width": 512, "height": 424,
                "fx": 365.5, "fy": 365.5, "cx": 254.9, "cy": 205.4,
                "distortion": { "model": "brown_conrady", "k1": 0, "k2": 0, "p1": 0, "p2": 0, "k3": 0 } },
    "depth_scale_m": 0.001,
    "invalid_depth_values": [0, 65535],
    "T_world_camera": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]],
    "workspace_world": { "min": [-0.8, -0.4, -0.05], "max": [0.8, 0.4, 0.5] }
  })");
  const Calibration c = calibration_from_json(j, "design.json");
  EXPECT_EQ(c.camera.width, 512);
  EXPECT_EQ(c.camera.cy, 205.4);
  EXPECT_TRUE(c.camera.distortion.is_zero());
  EXPECT_EQ(c.workspace_world->max.z(), 0.5);
  EXPECT_TRUE(c.T_world_camera.matrix().isIdentity());
}

TEST(CalibrationIo, WriteIsAtomicAndLeavesNoTemporaryFiles) {
  testing::TempDir dir;
  write_calibration(dir / "calibration.json", full_calibration());
  Calibration second = full_calibration();
  second.depth_scale_m = 0.0002;
  write_calibration(dir / "calibration.json", second);
  EXPECT_EQ(read_calibration(dir / "calibration.json").depth_scale_m, 0.0002);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(CalibrationIo, RefusesToWriteAnInvalidCalibration) {
  testing::TempDir dir;
  Calibration c = full_calibration();
  c.camera.fx = -1;
  EXPECT_THROW(write_calibration(dir / "calibration.json", c), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "calibration.json"));
}

// Each case edits a valid calibration and expects a message naming the field.
struct BadCase {
  const char* name;
  std::function<void(json&)> edit;
  const char* expected;
};

// Each case applied to a valid calibration gives a message naming the file and stating the expected problem.
template <std::size_t N>
void expect_each_named(const BadCase (&cases)[N]) {
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    json j = calibration_to_json(full_calibration());
    c.edit(j);
    const std::string message = error_of([&] { calibration_from_json(j, "cell/calibration.json"); });
    EXPECT_EQ(message.rfind("[recal] cell/calibration.json: ", 0), 0u) << message;
    EXPECT_NE(message.find(c.expected), std::string::npos) << message;
  }
}

TEST(CalibrationIoBadInput, EveryProblemNamesTheFileAndTheField) {
  const BadCase cases[] = {
      {"unknown format", [](json& j) { j["format"] = "recal-calibration/2"; }, "unknown format \"recal-calibration/2\""},
      {"no format", [](json& j) { j.erase("format"); }, "missing field format"},
      {"no camera", [](json& j) { j.erase("camera"); }, "missing field camera"},
      {"no fx", [](json& j) { j["camera"].erase("fx"); }, "missing field camera.fx"},
      {"no k3", [](json& j) { j["camera"]["distortion"].erase("k3"); }, "missing field camera.distortion.k3"},
      {"NaN fx written as null", [](json& j) { j["camera"]["fx"] = nullptr; }, "camera.fx must be a number, got null"},
      {"negative fx", [](json& j) { j["camera"]["fx"] = -365.0; }, "camera.fx must be positive"},
      {"zero fy", [](json& j) { j["camera"]["fy"] = 0; }, "camera.fy must be positive"},
      {"string cx", [](json& j) { j["camera"]["cx"] = "255"; }, "camera.cx must be a number, got string"},
      {"fractional width", [](json& j) { j["camera"]["width"] = 512.5; }, "camera.width must be an integer"},
      {"zero height", [](json& j) { j["camera"]["height"] = 0; }, "camera.height must be in [1, 65536]"},
      {"other model", [](json& j) { j["camera"]["model"] = "fisheye"; }, "camera.model must be \"pinhole\""},
      {"other distortion", [](json& j) { j["camera"]["distortion"]["model"] = "kannala_brandt"; },
       "camera.distortion.model"},
      {"zero scale", [](json& j) { j["depth_scale_m"] = 0; }, "depth_scale_m must be positive"},
      {"no scale", [](json& j) { j.erase("depth_scale_m"); }, "missing field depth_scale_m"},
      {"invalid code range", [](json& j) { j["invalid_depth_values"] = {0, 70000}; },
       "invalid_depth_values[1] must be in [0, 65535]"},
      {"depth range reversed", [](json& j) { j["depth_range_m"] = {4.5, 0.5}; }, "depth_range_m"},
      {"depth range size", [](json& j) { j["depth_range_m"] = {0.5}; }, "depth_range_m must be [near, far]"},
      {"no pose", [](json& j) { j.erase("T_world_camera"); }, "missing field T_world_camera"},
      {"scaled rotation", [](json& j) { j["T_world_camera"][0][0] = 1.001; }, "T_world_camera is not a rigid"},
      {"shear", [](json& j) { j["T_world_camera"][0][1] = 1e-3; }, "T_world_camera is not a rigid"},
      {"reflection", [](json& j) { j["T_world_camera"][2][2] = -1.0; }, "T_world_camera is not a rigid"},
      {"bad last row", [](json& j) { j["T_world_camera"][3][0] = 0.5; }, "T_world_camera is not a rigid"},
      {"3x4 pose", [](json& j) { j["T_world_camera"].erase(3); }, "T_world_camera must be a 4x4 matrix"},
      {"NaN in pose", [](json& j) { j["T_world_camera"][1][3] = nullptr; }, "T_world_camera[1][3] must be a number"},
      {"workspace min > max", [](json& j) { j["workspace_world"]["min"][0] = 2.0; }, "workspace_world"},
      {"workspace without max", [](json& j) { j["workspace_world"].erase("max"); },
       "missing field workspace_world.max"},
      {"empty detector", [](json& j) { j["keypoint_detector"] = ""; }, "keypoint_detector must not be empty"},
      {"parent frame not a string", [](json& j) { j["parent_frame"] = 3; }, "parent_frame must be a string"},
      {"child frame with a space", [](json& j) { j["child_frame"] = "my camera"; },
       "child_frame must be a ROS frame name"},
      {"parent frame with a leading slash", [](json& j) { j["parent_frame"] = "/world"; },
       "parent_frame must be a ROS frame name"},
      {"the same frame twice", [](json& j) { j["child_frame"] = j["parent_frame"]; },
       "parent_frame and child_frame must differ"},
  };
  expect_each_named(cases);
}

TEST(CalibrationIoBadInput, FilesThatAreNotJson) {
  testing::TempDir dir;
  const std::string good = calibration_to_json(full_calibration()).dump(2);
  std::string nan_text = good;
  nan_text.replace(nan_text.find("\"fx\": ") + 6, 5, "NaN,");
  const std::pair<std::string, const char*> cases[] = {
      {"", "not valid JSON (empty file"},
      {good.substr(0, good.size() / 2), "not valid JSON"},
      {"\x89PNG\r\n\x1a\n binary", "not valid JSON (line 1"},
      {nan_text, "NaN, Infinity"},
      {"[1, 2, 3]", "the calibration must be an object"},
  };
  for (const auto& [text, expected] : cases) {
    testing::write_file(dir / "calibration.json", text);
    const std::string message = error_of([&] { read_calibration(dir / "calibration.json"); });
    EXPECT_NE(message.find((dir / "calibration.json").string()), std::string::npos) << message;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
  EXPECT_NE(error_of([&] { read_calibration(dir / "absent.json"); }).find("does not exist"), std::string::npos);
}

// A field recal does not read is an error, not a warning: a misspelt optional field would otherwise be dropped
// without a word and change what recal does (a bench-moved recalibration without its workspace).
TEST(CalibrationIoBadInput, UnknownFieldsAreRefusedWithTheNearestKnownName) {
  const BadCase cases[] = {
      {"misspelt workspace",
       [](json& j) {
         j["worksapce_world"] = j["workspace_world"];
         j.erase("workspace_world");
       },
       "unknown field worksapce_world (did you mean workspace_world?)"},
      {"unit missing", [](json& j) { j["depth_scale"] = 0.001; },
       "unknown field depth_scale (did you mean depth_scale_m?)"},
      {"case", [](json& j) { j["T_World_Camera"] = j["T_world_camera"]; },
       "unknown field T_World_Camera (did you mean T_world_camera?)"},
      {"camera", [](json& j) { j["camera"]["fxx"] = 1.0; }, "unknown field camera.fxx (did you mean camera.fx?)"},
      {"distortion", [](json& j) { j["camera"]["distortion"]["k7"] = 0.0; },
       "unknown field camera.distortion.k7 (did you mean"},
      {"workspace corner", [](json& j) { j["workspace_world"]["mx"] = j["workspace_world"]["max"]; },
       "unknown field workspace_world.mx (did you mean workspace_world.max?)"},
      // Nothing near: the known names instead of a guess.
      {"nothing near", [](json& j) { j["colour_camera"] = json::object(); },
       "unknown field colour_camera (known fields: format, camera, depth_scale_m"},
  };
  expect_each_named(cases);
  // A misspelt required field is named as unknown, with the name it should have, before it is missed.
  json j = calibration_to_json(full_calibration());
  j["depth_scael_m"] = j["depth_scale_m"];
  j.erase("depth_scale_m");
  EXPECT_NE(error_of([&] { calibration_from_json(j, "c.json"); }).find("did you mean depth_scale_m?"),
            std::string::npos);
}

TEST(PoseJson, RoundTripsAndRejectsNonRigidMatrices) {
  const Eigen::Isometry3d T = make_pose(Eigen::Vector3d(1, 2, 3), 2.5, Eigen::Vector3d(-1, 0.5, 7));
  EXPECT_EQ(pose_from_json(pose_to_json(T), "t").matrix(), T.matrix());
  json j = pose_to_json(T);
  j[0][0] = 2.0;
  EXPECT_NE(error_of([&] { pose_from_json(j, "poses.json"); }).find("poses.json"), std::string::npos);
}

}  // namespace
}  // namespace recal
