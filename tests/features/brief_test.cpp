#include "recal/features/brief.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "feature_test_images.hpp"
#include "recal/core/error.hpp"
#include "recal/features/evaluation.hpp"
#include "recal/features/feature_extractor.hpp"
#include "recal/features/matching.hpp"
#include "recal/features/orientation.hpp"

namespace recal {
namespace {

TEST(Brief, PatternIsTheIsotropicGaussianOfThePaperAndFixedBySeed) {
  BriefOptions options;
  options.bits = 512;
  const Brief brief(options);
  ASSERT_EQ(brief.pattern().size(), 512u);
  double sum = 0, sum2 = 0;
  const int limit = options.patch_size / 2 - 1;
  for (const auto& p : brief.pattern()) {
    EXPECT_FALSE(p[0] == p[2] && p[1] == p[3]);
    for (int c : p) {
      ASSERT_LE(std::abs(c), limit);
      sum += c;
      sum2 += c * c;
    }
  }
  const double n = 512 * 4;
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.6);
  EXPECT_NEAR(sigma, options.patch_size / 5.0, 0.1 * options.patch_size / 5.0);  // G II: sigma = S / 5
  EXPECT_EQ(Brief(options).pattern(), brief.pattern());
  BriefOptions other = options;
  other.seed = 7;
  EXPECT_NE(Brief(other).pattern(), brief.pattern());
  // The first 128 tests of the 512-bit pattern are the 128-bit pattern: one seed, one sequence.
  BriefOptions short_options = options;
  short_options.bits = 128;
  const Brief short_brief(short_options);
  EXPECT_TRUE(std::equal(short_brief.pattern().begin(), short_brief.pattern().end(), brief.pattern().begin()));
}

TEST(Brief, EachBitIsTheIntensityTestOnTheSmoothedPatch) {
  cv::Mat image(120, 120, CV_8UC1);
  cv::RNG rng(1);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  const Brief brief;
  std::vector<cv::KeyPoint> keypoints = {cv::KeyPoint(60.2f, 59.7f, 7.0f), cv::KeyPoint(40, 70, 7.0f)};
  const cv::Mat descriptors = brief.describe(image, keypoints);
  ASSERT_EQ(descriptors.rows, 2);
  ASSERT_EQ(descriptors.cols, 32);
  const cv::Mat smoothed = brief.smooth(image);
  for (int k = 0; k < 2; ++k) {
    const int u = static_cast<int>(std::lround(keypoints[static_cast<std::size_t>(k)].pt.x));
    const int v = static_cast<int>(std::lround(keypoints[static_cast<std::size_t>(k)].pt.y));
    for (int i = 0; i < 256; ++i) {
      const auto& p = brief.pattern()[static_cast<std::size_t>(i)];
      const bool expected = smoothed.at<std::uint8_t>(v + p[1], u + p[0]) < smoothed.at<std::uint8_t>(v + p[3], u + p[2]);
      const bool bit = (descriptors.at<std::uint8_t>(k, i / 8) >> (i % 8)) & 1;
      ASSERT_EQ(bit, expected) << "keypoint " << k << " bit " << i;
    }
  }
}

TEST(Brief, DropsKeypointsWhosePatchLeavesTheImage) {
  const cv::Mat image(100, 100, CV_8UC1, cv::Scalar(50));
  const Brief brief;
  std::vector<cv::KeyPoint> keypoints = {cv::KeyPoint(50, 50, 7), cv::KeyPoint(3, 50, 7), cv::KeyPoint(50, 98, 7)};
  const cv::Mat descriptors = brief.describe(image, keypoints);
  ASSERT_EQ(keypoints.size(), 1u);
  EXPECT_EQ(keypoints[0].pt, cv::Point2f(50, 50));
  EXPECT_EQ(descriptors.rows, 1);
}

TEST(Brief, HammingDistanceMatchesOpenCv) {
  cv::Mat a(10, 64, CV_8U), b(10, 64, CV_8U);
  cv::RNG rng(4);
  rng.fill(a, cv::RNG::UNIFORM, 0, 256);
  rng.fill(b, cv::RNG::UNIFORM, 0, 256);
  for (int r = 0; r < 10; ++r) {
    for (const int bytes : {16, 32, 64, 13}) {
      EXPECT_EQ(hamming_distance(a.ptr<std::uint8_t>(r), b.ptr<std::uint8_t>(r), bytes),
                cv::norm(a.row(r).colRange(0, bytes), b.row(r).colRange(0, bytes), cv::NORM_HAMMING));
    }
  }
}

struct Distortion {
  double angle_deg, scale, noise;
};

// BRIEF against ORB's rotated-BRIEF descriptor on the very same FAST keypoints (those both can describe), so only
// the descriptor differs: correct matches (ratio test + mutual check, confirmed by H within 3 px) and precision.
void compare_descriptors(const BriefOptions& options, const std::vector<Distortion>& distortions, double& brief_correct,
                         double& orb_correct, double& brief_precision, double& orb_precision) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  const Brief brief(options);
  brief_correct = orb_correct = brief_precision = orb_precision = 0;
  int n = 0;
  for (const cv::Mat& image : images) {
    for (const Distortion& d : distortions) {
      const cv::Matx33d H = rotation_scale_homography({image.cols / 2.0, image.rows / 2.0}, d.angle_deg, d.scale);
      cv::Mat warped = warp_image(image, H, image.size());
      if (d.noise > 0) warped = testing::add_noise(warped, d.noise, 5);
      auto describe = [&](const cv::Mat& img, const cv::Mat& mask, Features& with_brief, Features& with_orb) {
        std::vector<cv::KeyPoint> keypoints;
        cv::FastFeatureDetector::create(20)->detect(img, keypoints, mask);
        cv::KeyPointsFilter::runByImageBorder(keypoints, img.size(), 40);
        cv::KeyPointsFilter::retainBest(keypoints, 500);
        assign_intensity_centroid_orientation(img, keypoints, 15);
        with_brief.keypoints = keypoints;
        with_brief.kind = with_orb.kind = DescriptorKind::kBinary;
        with_brief.descriptors = brief.describe(img, with_brief.keypoints);
        with_orb.keypoints = keypoints;
        cv::ORB::create(600, 1.2f, 1, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31)->compute(img, with_orb.keypoints,
                                                                                  with_orb.descriptors);
        ASSERT_EQ(with_brief.size(), keypoints.size());
        ASSERT_EQ(with_orb.size(), keypoints.size());
      };
      Features ba, bb, oa, ob;
      describe(image, overlap_mask(image.size(), H.inv(), image.size(), 8), ba, oa);
      describe(warped, overlap_mask(image.size(), H, image.size(), 8), bb, ob);
      const MatchingPrecision pb = matching_precision(ba.keypoints, bb.keypoints, match_features(ba, bb), H);
      const MatchingPrecision po = matching_precision(oa.keypoints, ob.keypoints, match_features(oa, ob), H);
      brief_correct += pb.correct;
      orb_correct += po.correct;
      brief_precision += pb.precision();
      orb_precision += po.precision();
      ++n;
    }
  }
  brief_correct /= n, orb_correct /= n, brief_precision /= n, orb_precision /= n;
}

// Upright BRIEF (the paper's) finds at least as many correct matches as ORB's descriptor under scale change, noise
// and a small combined motion, at 256 and 512 bits; under camera roll the steered pattern does (upright BRIEF loses
// matches from a few degrees on, as Calonder et al. show). Precision stays within two points of ORB's: BRIEF keeps
// more matches, a few more of them wrong.
TEST(Brief, MatchesAtLeastAsWellAsOrbsDescriptorUnderRotationScaleAndNoise) {
  if (testing::real_test_images().empty()) GTEST_SKIP() << "no shared images";
  struct Family {
    std::string name;
    std::vector<Distortion> distortions;
    bool steered;
  };
  const std::vector<Family> families = {
      {"rotation", {{3, 1, 0}, {6, 1, 0}, {10, 1, 0}}, true},
      {"scale", {{0, 0.9, 0}, {0, 1.1, 0}}, false},
      {"noise", {{0, 1, 4}, {0, 1, 8}}, false},
      {"together", {{4, 0.95, 3}, {-5, 1.05, 3}}, false},
  };
  for (const int bits : {256, 512}) {
    for (const Family& family : families) {
      BriefOptions options;
      options.bits = bits;
      options.oriented = family.steered;
      double bc = 0, oc = 0, bp = 0, op = 0;
      compare_descriptors(options, family.distortions, bc, oc, bp, op);
      EXPECT_GE(bc, oc) << bits << " bits, " << family.name;
      EXPECT_GE(bp, op - 0.02) << bits << " bits, " << family.name;
      EXPECT_GT(bp, 0.95) << bits << " bits, " << family.name;
    }
  }
}

// Upright BRIEF fails beyond its range, as the paper says; steered by the keypoint angle it holds at any rotation.
TEST(Brief, SteeredPatternHandlesLargeRotations) {
  if (testing::real_test_images().empty()) GTEST_SKIP() << "no shared images";
  const std::vector<Distortion> large = {{45, 1, 0}, {90, 1, 0}, {150, 1, 0}};
  BriefOptions upright, steered;
  steered.oriented = true;
  double bc = 0, oc = 0, bp = 0, op = 0;
  compare_descriptors(upright, large, bc, oc, bp, op);
  EXPECT_LT(bp, 0.3);
  compare_descriptors(steered, large, bc, oc, bp, op);
  EXPECT_GT(bp, 0.85);
}

// Matching precision of the registered extractors under general homographies (perspective included).
TEST(Brief, MatchesPreciselyUnderKnownHomographies) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  if (images.empty()) GTEST_SKIP() << "no shared images";
  const std::vector<cv::Matx33d> homographies = {
      cv::Matx33d(0.99, -0.04, 10, 0.03, 0.98, -5, 1.0e-4, -0.6e-4, 1),
      cv::Matx33d(1.04, 0.02, -15, -0.02, 1.03, -6, -0.8e-4, 1.0e-4, 1),
  };
  for (const std::string spec : {"fast+brief", "harris+brief", "fast+brief512", "fast+brief:oriented=1"}) {
    const auto extractor = make_feature_extractor(spec);
    double precision = 0;
    int correct = 0, n = 0;
    for (const cv::Mat& image : images) {
      for (const cv::Matx33d& H : homographies) {
        const cv::Mat warped = testing::add_noise(warp_image(image, H, image.size()), 2.0, 3);
        const Features a = extractor->extract(image, overlap_mask(image.size(), H.inv(), image.size(), 8));
        const Features b = extractor->extract(warped, overlap_mask(image.size(), H, image.size(), 8));
        const MatchingPrecision p = matching_precision(a.keypoints, b.keypoints, match_features(a, b), H);
        precision += p.precision();
        correct += p.correct;
        ++n;
      }
    }
    EXPECT_GT(precision / n, 0.9) << spec;
    EXPECT_GT(correct / n, 40) << spec;
  }
}

TEST(Brief, RejectsBadOptions) {
  BriefOptions bad;
  bad.bits = 300;
  EXPECT_THROW(Brief{bad}, Error);
  bad = BriefOptions{};
  bad.kernel_size = 8;
  EXPECT_THROW(Brief{bad}, Error);
  bad = BriefOptions{};
  bad.patch_size = 8;
  EXPECT_THROW(Brief{bad}, Error);
  std::vector<cv::KeyPoint> none;
  EXPECT_THROW(Brief().describe(cv::Mat(), none), Error);
}

}  // namespace
}  // namespace recal
