#include "recal/features/feature_extractor.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "feature_test_images.hpp"
#include "recal/core/error.hpp"
#include "recal/features/cv_view.hpp"
#include "recal/features/tone_map.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

cv::Mat first_real_image() {
  const std::vector<cv::Mat> images = testing::real_test_images();
  return images.empty() ? cv::Mat() : images.front();
}

TEST(FeatureExtractor, EveryMethodDetectsAndDescribesARealImage) {
  const cv::Mat image = first_real_image();
  if (image.empty()) GTEST_SKIP() << "no shared images";
  const std::vector<std::string> specs = {"harris", "harris+orb", "fast", "fast+orb", "sift", "surf", "surf128",
                                          "usurf", "orb", "brisk", "akaze", "kaze:max=300"};
  for (const std::string& spec : specs) {
    SCOPED_TRACE(spec);
    const auto extractor = make_feature_extractor(spec);
    const Features f = extractor->extract(image);
    EXPECT_GT(f.size(), 50u);
    EXPECT_LE(f.size(), static_cast<std::size_t>(extractor->config().max_features));
    ASSERT_EQ(f.descriptors.rows, static_cast<int>(f.size()));
    EXPECT_EQ(f.kind, extractor->descriptor_kind());
    EXPECT_EQ(f.descriptors.type(), f.kind == DescriptorKind::kBinary ? CV_8U : CV_32F);
    EXPECT_GT(f.timings.detect_ms, 0.0);
    for (const cv::KeyPoint& k : f.keypoints) {
      ASSERT_TRUE(k.pt.x >= 0 && k.pt.y >= 0 && k.pt.x < image.cols && k.pt.y < image.rows);
    }
  }
  EXPECT_EQ(make_feature_extractor("surf")->extract(image).descriptors.cols, 64);
  EXPECT_EQ(make_feature_extractor("surf128")->extract(image).descriptors.cols, 128);
  EXPECT_EQ(make_feature_extractor("fast+brief512")->extract(image).descriptors.cols, 64);
  EXPECT_EQ(make_feature_extractor("fast+brief128")->extract(image).descriptors.cols, 16);
}

TEST(FeatureExtractor, MaxFeaturesKeepsTheStrongest) {
  const cv::Mat image = first_real_image();
  if (image.empty()) GTEST_SKIP() << "no shared images";
  for (const std::string detector : {"fast", "surf", "orb", "brisk", "akaze", "sift"}) {
    const Features all = make_feature_extractor(detector + ":max=0")->extract(image);
    const Features few = make_feature_extractor(detector + ":max=50")->extract(image);
    ASSERT_EQ(few.size(), 50u) << detector;
    ASSERT_GT(all.size(), 50u) << detector;
    if (detector == "orb" || detector == "sift") continue;  // their own limit ranks inside the pyramid
    float weakest_kept = few.keypoints.front().response;
    for (const cv::KeyPoint& k : few.keypoints) weakest_kept = std::min(weakest_kept, k.response);
    int stronger = 0;
    for (const cv::KeyPoint& k : all.keypoints) stronger += k.response > weakest_kept;
    EXPECT_LE(stronger, 50) << detector;
  }
}

// A hint changes when FAST's corners are found, never which: on a noisier view of each real image (a later frame
// of the same scene) the keypoints and descriptors are the same with the hint of the first view, without a hint,
// and with a hint too strong for its first pass to find enough corners.
TEST(FeatureExtractor, FastFindsTheSameKeypointsWithADetectionHint) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  if (images.empty()) GTEST_SKIP() << "no shared images";
  int first_pass_enough = 0;  // cases where the hinted pass alone found max_features corners
  for (const std::string spec : {"fast+brief", "fast+orb", "fast+brief:max=300"}) {
    const auto extractor = make_feature_extractor(spec);
    const int max_features = extractor->config().max_features;
    FeatureConfig all_corners = extractor->config();
    all_corners.max_features = 0;
    const auto unlimited = make_feature_extractor(all_corners);
    for (std::size_t k = 0; k < images.size(); ++k) {
      SCOPED_TRACE(spec + " image " + std::to_string(k));
      const Features seen = extractor->extract(images[k]);  // any hint must do, even from fewer than max_features
      ASSERT_FALSE(seen.empty());
      float weakest = seen.keypoints.front().response;
      for (const cv::KeyPoint& p : seen.keypoints) weakest = std::min(weakest, p.response);
      const cv::Mat later = testing::add_noise(images[k], 4.0, 7 + k);
      const Features plain = extractor->extract(later);
      for (const float hint : {weakest, 10 * weakest}) {
        const Features hinted = extractor->extract(later, cv::Mat(), DetectionHint{hint});
        ASSERT_EQ(hinted.size(), plain.size());
        for (std::size_t i = 0; i < plain.size(); ++i) {
          ASSERT_EQ(hinted.keypoints[i].pt, plain.keypoints[i].pt) << i;
          ASSERT_EQ(hinted.keypoints[i].response, plain.keypoints[i].response) << i;
          ASSERT_EQ(hinted.keypoints[i].angle, plain.keypoints[i].angle) << i;
        }
        EXPECT_EQ(cv::norm(hinted.descriptors, plain.descriptors, cv::NORM_HAMMING), 0.0);
      }
      // The first pass runs at half the hint; it was enough when that many corners respond at least as strongly.
      int strong = 0;
      for (const cv::KeyPoint& p : unlimited->extract(later).keypoints) {
        strong += p.response >= static_cast<float>(static_cast<int>(0.5f * weakest));
      }
      first_pass_enough += strong >= max_features;
    }
  }
  EXPECT_GT(first_pass_enough, 0);  // the hinted pass itself is under test, not only the fall-back
}

TEST(FeatureExtractor, MaskRestrictsDetection) {
  const cv::Mat image = first_real_image();
  if (image.empty()) GTEST_SKIP() << "no shared images";
  cv::Mat mask(image.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, image.cols / 2, image.rows)).setTo(255);
  for (const std::string spec : {"harris", "fast", "surf", "orb", "sift", "akaze"}) {
    const Features f = make_feature_extractor(spec)->extract(image, mask);
    ASSERT_FALSE(f.empty()) << spec;
    for (const cv::KeyPoint& k : f.keypoints) EXPECT_LT(k.pt.x, image.cols / 2 + 1.0) << spec;
  }
}

TEST(FeatureExtractor, ExtractIrToneMapsFirst) {
  const cv::Mat image = first_real_image();
  if (image.empty()) GTEST_SKIP() << "no shared images";
  const cv::Mat ir = testing::synthetic_ir(image, cv::Mat(), 5);
  const auto extractor = make_feature_extractor("orb");
  const Features f = extractor->extract_ir(ir);
  EXPECT_GT(f.size(), 200u);
  EXPECT_GT(f.timings.tone_map_ms, 0.0);
  const Features same = extractor->extract(tone_map(ir, extractor->config().effective_tone_map()));
  EXPECT_EQ(same.size(), f.size());
  // The recal image overload gives the same.
  EXPECT_EQ(extractor->extract_ir(to_image16(ir)).size(), f.size());
}

TEST(FeatureExtractor, DeterministicAndThreadCountIndependent) {
  const cv::Mat image = first_real_image();
  if (image.empty()) GTEST_SKIP() << "no shared images";
  for (const std::string spec : {"surf", "fast+brief"}) {
    const Features one = make_feature_extractor(spec + ":threads=1")->extract(image);
    const Features two = make_feature_extractor(spec + ":threads=2")->extract(image);
    ASSERT_EQ(one.size(), two.size()) << spec;
    for (std::size_t i = 0; i < one.size(); ++i) {
      ASSERT_EQ(one.keypoints[i].pt, two.keypoints[i].pt) << spec;
      ASSERT_EQ(one.keypoints[i].angle, two.keypoints[i].angle) << spec;
    }
    EXPECT_EQ(cv::norm(one.descriptors, two.descriptors, cv::NORM_INF), 0.0) << spec;
  }
}

TEST(FeatureExtractor, RejectsBadImages) {
  const auto extractor = make_feature_extractor("orb");
  EXPECT_THROW(extractor->extract(cv::Mat()), Error);
  EXPECT_THROW(extractor->extract(cv::Mat(100, 100, CV_16UC1, cv::Scalar(0))), Error);
  EXPECT_THROW(extractor->extract(cv::Mat(100, 100, CV_8UC3, cv::Scalar(0))), Error);
  EXPECT_THROW(extractor->extract(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)), cv::Mat(50, 50, CV_8UC1)), Error);
  EXPECT_THROW(extractor->extract_ir(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0))), Error);
  EXPECT_THROW(make_feature_extractor("fast+brief:bits=100"), Error);
  EXPECT_THROW(make_feature_extractor("surf:octaves=9"), Error);
  EXPECT_THROW(make_feature_extractor("harris:threshold=2"), Error);
  // A flat image is not an error: no keypoints.
  for (const std::string spec : {"harris", "fast", "sift", "surf", "orb", "brisk", "akaze", "kaze"}) {
    const Features f = make_feature_extractor(spec)->extract(cv::Mat(120, 160, CV_8UC1, cv::Scalar(90)));
    EXPECT_TRUE(f.empty()) << spec;
    EXPECT_EQ(f.descriptors.rows, 0) << spec;
  }
}

TEST(CvView, SharesPixelsWithoutCopying) {
  Image<std::uint16_t> ir(4, 3, 7);
  const cv::Mat view = cv_view(ir);
  EXPECT_EQ(view.type(), CV_16UC1);
  EXPECT_EQ(view.ptr<std::uint16_t>(0), ir.pixels.data());
  ColorImage color(2, 2, Rgb8{255, 0, 0});
  const GrayImage gray = to_gray(color);
  EXPECT_EQ(gray.at(1, 1), 76);  // 0.299 * 255: red in RGB order
  EXPECT_THROW(to_gray_image(cv::Mat(2, 2, CV_16UC1)), Error);
}

}  // namespace
}  // namespace recal
