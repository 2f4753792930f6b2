#include "recal/features/surf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "feature_test_images.hpp"
#include "recal/core/error.hpp"
#include "recal/features/evaluation.hpp"
#include "recal/features/feature_extractor.hpp"
#include "recal/features/matching.hpp"

namespace recal {
namespace {

// A Gaussian blob of standard deviation `sigma` [px] at (x, y), darker (contrast < 0) or brighter than the ground.
cv::Mat blob_image(double x, double y, double sigma, double contrast) {
  cv::Mat image(200, 200, CV_8UC1);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const double r2 = (u - x) * (u - x) + (v - y) * (v - y);
      image.at<std::uint8_t>(v, u) = cv::saturate_cast<std::uint8_t>(128 + contrast * std::exp(-r2 / (2 * sigma * sigma)));
    }
  }
  return image;
}

const cv::KeyPoint* strongest(const std::vector<cv::KeyPoint>& keypoints) {
  return keypoints.empty() ? nullptr : &keypoints.front();  // detect() returns the strongest first
}

// A Gaussian blob is found where it is, at a scale proportional to its size (scale covariance), with the sign of
// its Laplacian. With the box filters the peak lies at s = 1.2 L / 9 of about 0.75 sigma, not at sigma as for the
// exact scale-normalised Hessian: the 9 x 9 box responds more broadly than a Gaussian of sigma 1.2.
TEST(Surf, FindsABlobAtItsPositionAndScale) {
  const Surf surf;
  const double x = 80.3, y = 77.6;
  std::vector<double> ratios;
  for (const double sigma : {3.0, 4.5, 6.0}) {
    SCOPED_TRACE(sigma);
    const std::vector<cv::KeyPoint> dark = surf.detect(blob_image(x, y, sigma, -100));
    const cv::KeyPoint* k = strongest(dark);
    ASSERT_NE(k, nullptr);
    EXPECT_NEAR(k->pt.x, x, 0.1);
    EXPECT_NEAR(k->pt.y, y, 0.1);
    ratios.push_back(1.2 * k->size / 9.0 / sigma);
    EXPECT_EQ(k->class_id, 1) << "dark blob: positive Laplacian";
    const std::vector<cv::KeyPoint> bright = surf.detect(blob_image(x, y, sigma, 100));
    ASSERT_FALSE(bright.empty());
    EXPECT_EQ(bright.front().class_id, -1);
    EXPECT_NEAR(bright.front().pt.x, x, 0.1);
  }
  for (const double r : ratios) EXPECT_NEAR(r, ratios.front(), 0.08 * ratios.front());
  EXPECT_NEAR(ratios.front(), 0.75, 0.15);
}

TEST(Surf, QuarterTurnGivesTheSameKeypointsAndDescriptors) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  if (images.empty()) GTEST_SKIP() << "no shared images";
  const cv::Mat& image = images.front();
  cv::Mat turned;
  cv::rotate(image, turned, cv::ROTATE_90_CLOCKWISE);  // (x, y) -> (rows - 1 - y, x), exact
  SurfOptions options;
  options.max_features = 300;
  const Surf surf(options);
  std::vector<cv::KeyPoint> a, b;
  cv::Mat da, db;
  surf.detect_and_describe(image, cv::Mat(), a, da);
  surf.detect_and_describe(turned, cv::Mat(), b, db);
  int found = 0, angle_ok = 0, descriptor_ok = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const cv::Point2f expected(static_cast<float>(image.rows - 1) - a[i].pt.y, a[i].pt.x);
    int best = -1;
    double best_d = 1.0;
    for (std::size_t j = 0; j < b.size(); ++j) {
      const double d = cv::norm(b[j].pt - expected);
      if (d < best_d) best_d = d, best = static_cast<int>(j);
    }
    if (best < 0) continue;
    ++found;
    const double turn = std::fmod(b[static_cast<std::size_t>(best)].angle - a[i].angle + 720.0, 360.0);
    angle_ok += std::abs(turn - 90.0) < 10.0;
    descriptor_ok += cv::norm(da.row(static_cast<int>(i)), db.row(best), cv::NORM_L2) < 0.3;
  }
  EXPECT_GT(found, 0.85 * a.size());
  EXPECT_GT(angle_ok, 0.8 * found);  // the rest are keypoints with two near-equal dominant directions
  EXPECT_GT(descriptor_ok, 0.85 * found);
}

TEST(Surf, DescriptorsAreUnitLengthIn64And128Dimensions) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  if (images.empty()) GTEST_SKIP() << "no shared images";
  for (const bool extended : {false, true}) {
    SurfOptions options;
    options.extended = extended;
    const Surf surf(options);
    std::vector<cv::KeyPoint> k;
    cv::Mat d;
    surf.detect_and_describe(images.front(), cv::Mat(), k, d);
    ASSERT_EQ(d.cols, extended ? 128 : 64);
    ASSERT_EQ(d.rows, static_cast<int>(k.size()));
    for (int r = 0; r < d.rows; ++r) ASSERT_NEAR(cv::norm(d.row(r)), 1.0, 1e-4);
  }
  SurfOptions upright;
  upright.upright = true;
  std::vector<cv::KeyPoint> k = Surf(upright).detect(images.front());
  Surf(upright).describe(images.front(), k);
  for (const cv::KeyPoint& kp : k) ASSERT_EQ(kp.angle, 0.0f);
}

struct Distortion {
  const char* name;
  double angle_deg, scale, noise;
};

// Mean repeatability of `spec` over the real images and one family of distortions, ORB given the same number of
// keypoints on each image pair.
void compare_with_orb(const std::string& spec, const std::vector<Distortion>& family, double& mine, double& orb,
                      double& my_precision, double& orb_precision) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  mine = orb = my_precision = orb_precision = 0;
  int n = 0;
  const auto extractor = make_feature_extractor(spec);
  for (const cv::Mat& image : images) {
    for (const Distortion& d : family) {
      const cv::Matx33d H = rotation_scale_homography({image.cols / 2.0, image.rows / 2.0}, d.angle_deg, d.scale);
      cv::Mat warped = warp_image(image, H, image.size());
      if (d.noise > 0) warped = testing::add_noise(warped, d.noise, 7);
      const cv::Mat mask_a = overlap_mask(image.size(), H.inv(), image.size(), 8);
      const cv::Mat mask_b = overlap_mask(image.size(), H, image.size(), 8);
      const Features a = extractor->extract(image, mask_a), b = extractor->extract(warped, mask_b);
      const int count = static_cast<int>(std::min(a.size(), b.size()));
      const auto orb_extractor = make_feature_extractor("orb:max=" + std::to_string(count));
      const Features oa = orb_extractor->extract(image, mask_a), ob = orb_extractor->extract(warped, mask_b);
      mine += repeatability(a.keypoints, b.keypoints, H, image.size(), image.size(), 2.0).rate();
      orb += repeatability(oa.keypoints, ob.keypoints, H, image.size(), image.size(), 2.0).rate();
      my_precision += matching_precision(a.keypoints, b.keypoints, match_features(a, b), H).precision();
      orb_precision += matching_precision(oa.keypoints, ob.keypoints, match_features(oa, ob), H).precision();
      ++n;
    }
  }
  mine /= n, orb /= n, my_precision /= n, orb_precision /= n;
}

// The bar: SURF's repeatability under synthetic rotation, scale and noise at least as good as ORB's on the
// same images, with the same number of keypoints. (Repeatability: keypoints found again within 2 px.)
TEST(Surf, RepeatsAtLeastAsWellAsOrbUnderRotationScaleAndNoise) {
  if (testing::real_test_images().empty()) GTEST_SKIP() << "no shared images";
  const std::vector<std::pair<std::string, std::vector<Distortion>>> families = {
      {"rotation", {{"5 deg", 5, 1, 0}, {"10 deg", 10, 1, 0}, {"20 deg", 20, 1, 0}, {"90 deg", 90, 1, 0}}},
      {"scale", {{"0.9", 0, 0.9, 0}, {"1.1", 0, 1.1, 0}, {"1.25", 0, 1.25, 0}}},
      {"noise", {{"sigma 4", 0, 1, 4}, {"sigma 8", 0, 1, 8}}},
  };
  for (const auto& [family, distortions] : families) {
    double surf = 0, orb = 0, surf_precision = 0, orb_precision = 0;
    compare_with_orb("surf:max=0", distortions, surf, orb, surf_precision, orb_precision);
    EXPECT_GE(surf, orb) << family << ": SURF " << surf << " ORB " << orb;
    EXPECT_GT(surf_precision, 0.9) << family;
  }
}

// Descriptor matching precision under general homographies (perspective included): the share of ratio-tested,
// mutual matches that the homography confirms within 3 px.
TEST(Surf, MatchesPreciselyUnderKnownHomographies) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  if (images.empty()) GTEST_SKIP() << "no shared images";
  const std::vector<cv::Matx33d> homographies = {
      cv::Matx33d(0.98, -0.06, 14, 0.05, 0.97, -6, 1.2e-4, -0.8e-4, 1),
      cv::Matx33d(1.06, 0.03, -20, -0.04, 1.04, -8, -1.0e-4, 1.5e-4, 1),
      rotation_scale_homography({256, 212}, -12, 0.92),
  };
  for (const std::string spec : {"surf", "surf128", "usurf"}) {
    const auto extractor = make_feature_extractor(spec);
    const auto orb = make_feature_extractor("orb");
    double precision = 0, orb_precision = 0;
    int correct = 0, n = 0;
    for (const cv::Mat& image : images) {
      for (const cv::Matx33d& H : homographies) {
        const cv::Mat warped = testing::add_noise(warp_image(image, H, image.size()), 2.0, 9);
        const cv::Mat mask_a = overlap_mask(image.size(), H.inv(), image.size(), 8);
        const cv::Mat mask_b = overlap_mask(image.size(), H, image.size(), 8);
        const Features a = extractor->extract(image, mask_a), b = extractor->extract(warped, mask_b);
        const MatchingPrecision p = matching_precision(a.keypoints, b.keypoints, match_features(a, b), H);
        const Features oa = orb->extract(image, mask_a), ob = orb->extract(warped, mask_b);
        orb_precision += matching_precision(oa.keypoints, ob.keypoints, match_features(oa, ob), H).precision();
        precision += p.precision();
        correct += p.correct;
        ++n;
      }
    }
    EXPECT_GT(precision / n, 0.9) << spec;
    EXPECT_GE(precision / n, orb_precision / n - 0.03) << spec;
    EXPECT_GT(correct / n, 40) << spec;
  }
}

TEST(Surf, RejectsBadOptionsAndImages) {
  SurfOptions bad;
  bad.octaves = 0;
  EXPECT_THROW(Surf{bad}, Error);
  bad = SurfOptions{};
  bad.layers = 2;
  EXPECT_THROW(Surf{bad}, Error);
  bad = SurfOptions{};
  bad.hessian_threshold = -1;
  EXPECT_THROW(Surf{bad}, Error);
  const Surf surf;
  EXPECT_THROW(surf.detect(cv::Mat()), Error);
  EXPECT_THROW(surf.detect(cv::Mat(50, 50, CV_32F)), Error);
  // Too small for any filter: no keypoints, no error.
  EXPECT_TRUE(surf.detect(cv::Mat(12, 12, CV_8UC1, cv::Scalar(3))).empty());
}

}  // namespace
}  // namespace recal
