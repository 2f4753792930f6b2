#include "recal/sim/scene_json.hpp"

#include <gtest/gtest.h>

#include "recal/core/error.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "support/test_data.hpp"

namespace recal::sim {
namespace {

using nlohmann::json;

// The message of the recal::Error that parsing `j` throws (kBadInput), or "" when it parses.
std::string parse_error(const json& j) {
  try {
    scene_from_json(j, "cell.json");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
    return e.what();
  }
  return "";
}

json minimal() {
  return {{"format", "recal-scene/1"},
          {"objects", json::array({{{"type", "box"}, {"position", {0, 0, 0}}, {"size", {0.1, 0.1, 0.1}}}})}};
}

TEST(SceneJson, BuiltInScenesParseAndVaryWithTheSeed) {
  for (const std::string& name : builtin_scene_names()) {
    const Scene a = builtin_scene(name, 0);
    EXPECT_EQ(a.name, name);
    EXPECT_EQ(a.people.size(), 2u);
    // The description survives a round trip through text.
    const Scene b = scene_from_json(json::parse(builtin_scene_json(name, 0).dump()), name);
    EXPECT_EQ(a.objects.size(), b.objects.size());
  }
  const Scene filled = builtin_scene("filled-bench", 0);
  EXPECT_GT(filled.objects.size(), 30u);
  const Scene varied = builtin_scene("filled-bench", 5);
  ASSERT_EQ(varied.objects.size(), filled.objects.size());
  const std::size_t bin = *filled.find_object("bin-dark");
  EXPECT_FALSE(varied.objects[bin].T_parent_object.isApprox(filled.objects[bin].T_parent_object));
  EXPECT_TRUE(builtin_scene("filled-bench", 5).objects[bin].T_parent_object.isApprox(varied.objects[bin].T_parent_object));
  EXPECT_GT(builtin_scene("cluttered-bench", 0).objects.size(), filled.objects.size() + 20);
}

TEST(SceneJson, WorkspaceIsTheBenchRegion) {
  const Scene scene = builtin_scene("filled-bench");
  const AlignedBox box = scene.workspace_world();
  EXPECT_NEAR(box.min.x(), -0.82, 1e-9);
  EXPECT_NEAR(box.max.y(), 0.42, 1e-9);
  EXPECT_NEAR(box.min.z(), -0.05, 1e-9);
  EXPECT_GT(box.max.z(), 0.6);  // the pegboard is 0.6 m tall
  EXPECT_LT(box.max.z(), 0.75);
}

TEST(SceneJson, DefaultCameraLooksDownAtTheBench) {
  const Scene scene = scene_from_json(minimal(), "cell.json");
  const Eigen::Vector3d optical_axis = scene.T_world_camera.linear().col(2);
  EXPECT_LT(optical_axis.z(), -0.9);  // mostly down
  EXPECT_GT(scene.T_world_camera.translation().z(), 1.2);
  EXPECT_LT(scene.T_world_camera.translation().z(), 1.6);
  EXPECT_GT(scene.T_world_camera.linear().col(0).x(), 0.99);  // image x along the bench
}

TEST(SceneJson, ErrorsNameTheField) {
  json j = minimal();
  j["objects"][0]["size"] = {0.1, -1, 0.1};
  EXPECT_NE(parse_error(j).find("cell.json: objects[0].size must be an array of 3 numbers"), std::string::npos)
      << parse_error(j);
  j = minimal();
  j["objects"][0]["sise"] = 1;
  EXPECT_NE(parse_error(j).find("objects[0].sise is not a known field"), std::string::npos) << parse_error(j);
  j = minimal();
  j["objects"][0]["type"] = "teapot";
  EXPECT_NE(parse_error(j).find("objects[0].type 'teapot' is not an object type"), std::string::npos);
  j = minimal();
  j["objects"][0]["material"] = "unobtainium";
  EXPECT_NE(parse_error(j).find("objects[0].material names no material preset"), std::string::npos);
  j = minimal();
  j["bench"] = {{"height", "tall"}};
  EXPECT_NE(parse_error(j).find("bench.height must be a number"), std::string::npos);
  j = minimal();
  j["format"] = "recal-scene/2";
  EXPECT_NE(parse_error(j).find("format must be \"recal-scene/1\""), std::string::npos);
  j = minimal();
  j["people"] = {{{"position", {0.0}}}};
  EXPECT_NE(parse_error(j).find("people[0].position must be an array of 2 numbers"), std::string::npos);
  j = minimal();
  j["camera"] = {{"T_world_camera", {{1, 0, 0, 0}, {0, 2, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}};
  EXPECT_NE(parse_error(j).find("camera.T_world_camera"), std::string::npos);
  j = minimal();
  j["sensor"] = {{"lateral_noise_px", 9}};
  EXPECT_NE(parse_error(j).find("sensor.lateral_noise_px must be a number in [0, 5]"), std::string::npos);
  j = minimal();
  j["objects"][0]["material"] = {{"pattern", "paisley"}};
  EXPECT_NE(parse_error(j).find("objects[0].material.pattern must be one of"), std::string::npos);
  j = minimal();
  j["objects"].push_back(j["objects"][0]);
  j["objects"][0]["name"] = j["objects"][1]["name"] = "same";
  EXPECT_NE(parse_error(j).find("objects[1].name 'same' is used by another object"), std::string::npos);
  EXPECT_NE(parse_error(json::array()).find("cell.json: document must be a JSON object"), std::string::npos);
}

TEST(SceneJson, FileErrorsNameTheFile) {
  const recal::testing::TempDir dir;
  recal::testing::write_file(dir / "broken.json", "{\"objects\": [");
  try {
    read_scene(dir / "broken.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json: is not valid JSON"), std::string::npos) << e.what();
    EXPECT_EQ(e.kind(), ErrorKind::kBadInput);
  }
  EXPECT_THROW(load_scene((dir / "missing.json").string()), Error);
  recal::testing::write_file(dir / "cell.json", minimal().dump());
  EXPECT_EQ(load_scene((dir / "cell.json").string()).objects.size(), 1u);
}

TEST(SceneJson, SensorOverridesApply) {
  json j = minimal();
  j["sensor"] = {{"lateral_noise_px", 0.2}, {"multipath", true}, {"min_amplitude", 10}};
  const Scene scene = scene_from_json(j, "cell.json");
  EXPECT_DOUBLE_EQ(scene.sensor.lateral_noise_px, 0.2);
  EXPECT_TRUE(scene.sensor.multipath);
  EXPECT_DOUBLE_EQ(scene.sensor.min_amplitude, 10.0);
}

}  // namespace
}  // namespace recal::sim
