#include "recal/sim/texture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/renderer.hpp"

namespace recal::sim {
namespace {

Material material(const std::string& preset) {
  Material m;
  EXPECT_TRUE(material_preset(preset, m)) << preset;
  return m;
}

TEST(Texture, FilteredAlbedoIsTheMeanOverTheFootprint) {
  // The analytic box filter of a pattern equals the average of dense point samples over the same square.
  for (const char* preset : {"printed", "code", "checker", "hazard-stripes", "cardboard", "barcode"}) {
    const Material m = material(preset);
    for (int k = 0; k < 20; ++k) {
      const double s = 0.0137 * k + 0.3, t = 0.0091 * k - 0.2;
      const double w = 0.002;  // below two cells of every pattern here: the filter is exact
      double sum = 0.0;
      const int n = 40;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          sum += albedo_at(m, s - w / 2 + (i + 0.5) * w / n, t - w / 2 + (j + 0.5) * w / n, 0.0);
        }
      }
      EXPECT_NEAR(albedo_at(m, s, t, w), sum / (n * n), 0.03) << preset << " sample " << k;
    }
  }
}

TEST(Texture, PatternsVaryWithinTheirAlbedoRange) {
  for (const std::string& name : material_preset_names()) {
    const Material m = material(name);
    double lo = 1e9, hi = -1e9;
    for (int k = 0; k < 400; ++k) {
      const double a = albedo_at(m, 0.0123 * k, std::fmod(0.0071 * k * k, 0.97), 0.002);
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    const double top = std::max({m.albedo, m.ink, m.paper});
    EXPECT_GE(lo, 0.0) << name;
    EXPECT_LE(hi, top + 1e-9) << name;
    if (m.pattern != Pattern::kPlain) {
      EXPECT_GT(hi - lo, 0.02) << name << " shows no texture";
    }
  }
}

TEST(Texture, FilledBenchIrHasKeypoints) {
  // The study found keypoints with SURF on the IR image of a filled bench; the simulated IR must carry real
  // structure. ORB and FAST on the tone-mapped IR (as recal's keypoint stage sees it).
  const Scene scene = builtin_scene("filled-bench");
  const Renderer renderer(Intrinsics::kinect_v2(), scene.sensor);
  const RenderResult r = renderer.render(snapshot(scene, SceneState{}), scene.T_world_camera);
  cv::Mat ir(424, 512, CV_16UC1, const_cast<std::uint16_t*>(r.frame.ir->pixels.data()));
  cv::Mat ir_float, tone;
  ir.convertTo(ir_float, CV_32F);
  cv::sqrt(ir_float, ir_float);  // a square-root tone map evens out the 1/r^2 fall-off
  double max_value = 0;
  cv::minMaxLoc(ir_float, nullptr, &max_value);
  ir_float.convertTo(tone, CV_8U, 255.0 / max_value);
  std::vector<cv::KeyPoint> orb, fast;
  cv::ORB::create(1000)->detect(tone, orb);
  cv::FastFeatureDetector::create(20)->detect(tone, fast);
  EXPECT_GE(orb.size(), 100u);
  EXPECT_GE(fast.size(), 100u);
  // And the empty table is poor in texture, as in the study.
  const Scene empty = builtin_scene("empty-table");
  const RenderResult e = renderer.render(snapshot(empty, SceneState{}), empty.T_world_camera);
  cv::Mat empty_ir(424, 512, CV_16UC1, const_cast<std::uint16_t*>(e.frame.ir->pixels.data()));
  empty_ir.convertTo(ir_float, CV_32F);
  cv::sqrt(ir_float, ir_float);
  ir_float.convertTo(tone, CV_8U, 255.0 / max_value);
  std::vector<cv::KeyPoint> empty_fast;
  cv::FastFeatureDetector::create(20)->detect(tone, empty_fast);
  EXPECT_LT(empty_fast.size() * 2, fast.size());
}

}  // namespace
}  // namespace recal::sim
