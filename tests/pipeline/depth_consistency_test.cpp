// compare_with_reference against the plain per-point loop written out here (transform, project, classify, count),
// on a simulated frame pair with the Kinect v2 distortion, people moving between the frames, invalid pixels,
// non-finite points and normals, and the workspace mask either way round.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "recal/pipeline/depth_consistency.hpp"
#include "scenario_fixture.hpp"

namespace recal {
namespace {

// The relation of depth_consistency.hpp's comment, one point at a time.
struct PlainClassifier {
  float a_mm, b_mm_per_m, c_mm_per_m2, noise_factor, margin_m, gross_factor, gross_min_m, inverse_fx;

  PlainClassifier(const ConsistencyOptions& o, double fx)
      : a_mm(static_cast<float>(o.noise.a_mm)),
        b_mm_per_m(static_cast<float>(o.noise.b_mm_per_m)),
        c_mm_per_m2(static_cast<float>(o.noise.c_mm_per_m2)),
        noise_factor(static_cast<float>(o.noise_factor)),
        margin_m(static_cast<float>(o.margin_m)),
        gross_factor(static_cast<float>(o.gross_factor)),
        gross_min_m(static_cast<float>(o.gross_min_m)),
        inverse_fx(static_cast<float>(1.0 / fx)) {}

  DepthRelation classify(const Eigen::Vector3f& p, const Eigen::Vector3f& q, const Eigen::Vector3f& n,
                         float& plane_distance_m) const {
    const Eigen::Vector3f d = p - q;
    plane_distance_m = n.dot(d);
    const float z = q.z();
    const float tau = noise_factor * std::max(0.1f, a_mm + z * (b_mm_per_m + c_mm_per_m2 * z)) * 1e-3f + margin_m;
    const float reach = tau + 4 * z * inverse_fx;
    if (std::abs(plane_distance_m) <= tau && d.squaredNorm() <= reach * reach) return DepthRelation::kConsistent;
    const float gross = std::max(gross_min_m, gross_factor * tau);
    return d.squaredNorm() <= gross * gross ? DepthRelation::kNearMiss : DepthRelation::kUnrelated;
  }
};

ConsistencyCounts plain_compare(const PointCloud& current, const Eigen::Isometry3d& T_reference_current,
                                const PointCloud& reference, const Intrinsics& camera,
                                const ConsistencyOptions& options) {
  const Eigen::Matrix3f R = T_reference_current.linear().cast<float>();
  const Eigen::Vector3f t = T_reference_current.translation().cast<float>();
  const DistortionF distortion(camera.distortion);
  const PlainClassifier classifier(options, camera.fx);
  const int tile = options.tile_size_px;
  const int tiles_x = (camera.width + tile - 1) / tile, tiles_y = (camera.height + tile - 1) / tile;
  std::vector<std::size_t> tile_consistent(static_cast<std::size_t>(tiles_x * tiles_y)), tile_near(tile_consistent);
  ConsistencyCounts counts;
  const std::size_t step = current.organized() ? static_cast<std::size_t>(options.stride) : 1;
  const std::size_t rows = current.organized() ? current.height : 1;
  for (std::size_t row = 0; row < rows; row += step) {
    for (std::size_t col = 0; col < current.width; col += step) {
      const std::size_t i = row * current.width + col;
      if (!current.is_valid(i) || !current.points[i].allFinite()) continue;
      const Eigen::Vector3f p = R * current.points[i] + t;
      if (!(p.z() > 0.05f)) {
        ++counts.outside;
        continue;
      }
      float x = p.x() / p.z(), y = p.y() / p.z();
      if (!camera.distortion.is_zero()) distort_in_place(distortion, distortion.rational, x, y);
      const float pu = static_cast<float>(camera.fx) * x + static_cast<float>(camera.cx);
      const float pv = static_cast<float>(camera.fy) * y + static_cast<float>(camera.cy);
      if (!(pu > -0.5f && pv > -0.5f && pu < static_cast<float>(camera.width) - 0.5f &&
            pv < static_cast<float>(camera.height) - 0.5f)) {
        ++counts.outside;
        continue;
      }
      const int u = static_cast<int>(std::lround(std::floor(pu + 0.5f)));
      const int v = static_cast<int>(std::lround(std::floor(pv + 0.5f)));
      const std::size_t j = static_cast<std::size_t>(v) * reference.width + static_cast<std::size_t>(u);
      const bool in_mask = options.reference_mask == nullptr ||
                           (((*options.reference_mask)[j] != 0) != options.invert_mask);
      if (!reference.valid[j] || !in_mask || !reference.normals[j].allFinite()) {
        ++counts.outside;
        continue;
      }
      float r = 0;
      const DepthRelation relation = classifier.classify(p, reference.points[j], reference.normals[j], r);
      const std::size_t k = static_cast<std::size_t>((v / tile) * tiles_x + u / tile);
      ++counts.compared;
      if (relation == DepthRelation::kConsistent) {
        ++counts.consistent;
        ++tile_consistent[k];
        counts.sum_sq_residual_m2 += static_cast<double>(r) * r;
      } else if (relation == DepthRelation::kNearMiss) {
        ++counts.near_miss;
        ++tile_near[k];
      } else {
        ++counts.unrelated;
      }
    }
  }
  for (std::size_t k = 0; k < tile_consistent.size(); ++k) {
    const std::size_t n = tile_consistent[k] + tile_near[k];
    if (n < options.min_tile_points) continue;
    ++counts.tiles_judged;
    counts.tiles_agreeing += tile_consistent[k] >= options.tile_agreement * static_cast<double>(n);
  }
  return counts;
}

void expect_same(const ConsistencyCounts& fast, const ConsistencyCounts& plain, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(fast.compared, plain.compared);
  EXPECT_EQ(fast.consistent, plain.consistent);
  EXPECT_EQ(fast.near_miss, plain.near_miss);
  EXPECT_EQ(fast.unrelated, plain.unrelated);
  EXPECT_EQ(fast.outside, plain.outside);
  EXPECT_EQ(fast.tiles_judged, plain.tiles_judged);
  EXPECT_EQ(fast.tiles_agreeing, plain.tiles_agreeing);
  // The same squares added in the same order.
  EXPECT_EQ(fast.sum_sq_residual_m2, plain.sum_sq_residual_m2);
}

TEST(DepthClassifier, MatchesThePlainRelationBitForBit) {
  ConsistencyOptions options;
  options.noise = DepthNoiseModel{};
  const DepthClassifier classifier(options, 366.4);
  const PlainClassifier plain(options, 366.4);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> offset(-0.08f, 0.08f), depth(0.3f, 6.0f), unit(-1.0f, 1.0f);
  int seen[3] = {0, 0, 0};
  for (int k = 0; k < 200000; ++k) {
    const Eigen::Vector3f q(unit(rng), unit(rng), depth(rng));
    const float scale = k % 3 == 0 ? 0.05f : 1.0f;  // a third within a few millimetres: thresholds are hit often
    const Eigen::Vector3f p = q + scale * Eigen::Vector3f(offset(rng), offset(rng), offset(rng));
    Eigen::Vector3f n(unit(rng), unit(rng), unit(rng));
    n.normalize();
    if (k % 1000 == 0) n.x() = std::numeric_limits<float>::quiet_NaN();
    float r_fast = 0, r_plain = 0;
    const DepthRelation fast = classifier.classify(p, q, n, r_fast);
    const DepthRelation expected = plain.classify(p, q, n, r_plain);
    ASSERT_EQ(fast, expected) << k;
    if (!std::isnan(r_plain)) {
      ASSERT_EQ(r_fast, r_plain) << k;
    }
    ++seen[static_cast<int>(expected)];
  }
  EXPECT_GT(seen[0], 10000);  // every relation well represented
  EXPECT_GT(seen[1], 10000);
  EXPECT_GT(seen[2], 10000);
}

class CompareWithReference : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new testing::PipelineScenario(testing::make_pipeline_scenario("people", "", 5));
    // Damage both frames the way real ones are damaged: holes, a few non-finite points marked valid, normals
    // that could not be estimated.
    const ReferenceModel& model = *scenario_->reference;
    current_ = new PointCloud;
    model.backprojector().backproject(scenario_->current().depth, *current_);
    reference_ = new PointCloud(model.cloud());
    std::mt19937 rng(3);
    std::uniform_int_distribution<std::size_t> pixel(0, current_->size() - 1);
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    for (int k = 0; k < 5000; ++k) current_->valid[pixel(rng)] = 0;
    for (int k = 0; k < 300; ++k) {
      const std::size_t i = pixel(rng);
      current_->valid[i] = 1;
      current_->points[i] = Eigen::Vector3f(k % 2 ? inf : 0.1f, 0.2f, k % 3 ? nan : 1.0f);
    }
    for (int k = 0; k < 5000; ++k) reference_->valid[pixel(rng)] = 0;
    for (int k = 0; k < 2000; ++k) reference_->normals[pixel(rng)].y() = nan;
  }
  static void TearDownTestSuite() {
    delete scenario_;
    delete current_;
    delete reference_;
  }

  static ConsistencyOptions options(int stride) {
    ConsistencyOptions o;
    o.noise = scenario_->reference->calibration().depth_noise;
    o.stride = stride;
    return o;
  }
  static const Intrinsics& camera() { return scenario_->reference->calibration().camera; }
  static std::vector<Eigen::Isometry3d> poses() {
    Eigen::Isometry3d off = scenario_->truth();
    off.pretranslate(Eigen::Vector3d(0.004, -0.002, 0.003));
    off.rotate(Eigen::AngleAxisd(0.3 * M_PI / 180, Eigen::Vector3d(0.3, 1, 0.2).normalized()));
    return {scenario_->truth(), Eigen::Isometry3d::Identity(), off};
  }

  static testing::PipelineScenario* scenario_;
  static PointCloud* current_;
  static PointCloud* reference_;
};
testing::PipelineScenario* CompareWithReference::scenario_ = nullptr;
PointCloud* CompareWithReference::current_ = nullptr;
PointCloud* CompareWithReference::reference_ = nullptr;

TEST_F(CompareWithReference, CountsEqualThePlainLoop) {
  ASSERT_FALSE(camera().distortion.is_zero());  // the distorted projection is what is under test
  ASSERT_TRUE(scenario_->reference->has_workspace());
  const std::vector<std::uint8_t>& workspace = scenario_->reference->workspace_mask();
  const std::vector<Eigen::Isometry3d> all = poses();
  for (std::size_t k = 0; k < all.size(); ++k) {
    for (int stride : {1, 2, 3, 4, 7}) {  // 3 and 7: rows end in a partial group of eight
      for (int mask = 0; mask < 3; ++mask) {
        ConsistencyOptions o = options(stride);
        o.reference_mask = mask == 0 ? nullptr : &workspace;
        o.invert_mask = mask == 2;
        const ConsistencyCounts fast = compare_with_reference(*current_, all[k], *reference_, camera(), o);
        const ConsistencyCounts plain = plain_compare(*current_, all[k], *reference_, camera(), o);
        expect_same(fast, plain, "pose " + std::to_string(k) + " stride " + std::to_string(stride) + " mask " +
                                     std::to_string(mask));
        if (k == 0 && mask == 0) {  // at the true pose most of the frame agrees: the test compares real work
          EXPECT_GT(fast.agreement(), 0.9);
          EXPECT_GT(fast.near_miss + fast.unrelated, 100u);
        }
      }
    }
  }
}

TEST_F(CompareWithReference, CountsEqualThePlainLoopWithoutDistortionAndUnorganized) {
  Intrinsics pinhole = camera();
  pinhole.distortion = Distortion{};
  const PointCloud unorganized = drop_invalid(*current_);
  for (const Eigen::Isometry3d& T : poses()) {
    const ConsistencyOptions o = options(2);
    expect_same(compare_with_reference(*current_, T, *reference_, pinhole, o),
                plain_compare(*current_, T, *reference_, pinhole, o), "pinhole");
    expect_same(compare_with_reference(unorganized, T, *reference_, camera(), o),
                plain_compare(unorganized, T, *reference_, camera(), o), "unorganized");
  }
}

}  // namespace
}  // namespace recal
