#include "recal/features/tone_map.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <cmath>
#include <set>

#include "feature_test_images.hpp"
#include "recal/core/error.hpp"
#include "recal/features/cv_view.hpp"
#include "recal/features/evaluation.hpp"
#include "recal/features/feature_extractor.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

// A ramp 1..10000 with a few hot pixels at 65535: percentiles must ignore the hot pixels.
cv::Mat ramp_with_hot_pixels() {
  cv::Mat ir(100, 100, CV_16UC1);
  for (int i = 0; i < 10000; ++i) ir.at<std::uint16_t>(i / 100, i % 100) = static_cast<std::uint16_t>(i + 1);
  for (int i = 0; i < 20; ++i) ir.at<std::uint16_t>(0, i) = 65535;
  return ir;
}

TEST(ToneMap, PercentileClippingIgnoresHotPixelsAndZeros) {
  cv::Mat ir = ramp_with_hot_pixels();
  ir.at<std::uint16_t>(99, 99) = 0;  // no return
  ToneMapOptions options;
  options.curve = ToneCurve::kLinear;
  options.low_percentile = 1.0;
  options.high_percentile = 99.0;
  ToneMapRange range;
  const cv::Mat out = tone_map(ir, options, &range);
  ASSERT_EQ(out.type(), CV_8UC1);
  // 1% and 99% of the 9999 measured pixels: about 100 and 9900, far below the hot pixels.
  // Measured: 21..9999 (the first 20 ramp values are the hot pixels, the last is "no return"); 9979 pixels.
  EXPECT_NEAR(range.low, 120, 1);
  EXPECT_NEAR(range.high, 9900, 1);
  // Counting saturation as a measurement drags the high percentile up.
  options.ignore_saturated = false;
  options.high_percentile = 99.9;
  ToneMapRange with_saturation;
  tone_map(ir, options, &with_saturation);
  EXPECT_EQ(with_saturation.high, 65535);
  EXPECT_EQ(out.at<std::uint8_t>(99, 99), 0);   // no return stays black
  EXPECT_EQ(out.at<std::uint8_t>(0, 0), 255);   // hot pixel clipped
  // Mid-range maps to the middle of 0..255 with the linear curve.
  const std::uint16_t mid = static_cast<std::uint16_t>((range.low + range.high) / 2);
  cv::Mat with_range = ir.clone();
  with_range.at<std::uint16_t>(50, 50) = mid;
  options.ignore_saturated = true;
  options.high_percentile = 99.0;
  EXPECT_NEAR(tone_map(with_range, options).at<std::uint8_t>(50, 50), 128, 1);
}

// Every raw value maps to its curve value in 0..255, rounded: 0 up to the low percentile, 255 from the high one.
TEST(ToneMap, EveryRawValueMapsToItsRoundedCurveValue) {
  const cv::Mat ir = ramp_with_hot_pixels();
  ToneMapOptions options;
  options.curve = ToneCurve::kLinear;
  ToneMapRange range;
  const cv::Mat out = tone_map(ir, options, &range);
  const double span = static_cast<double>(range.high) - static_cast<double>(range.low);
  for (int i = 20; i < 10000; ++i) {  // the ramp: raw value i + 1
    const double raw = i + 1;
    const long expected =
        raw <= range.low ? 0 : raw >= range.high ? 255 : std::lround(255.0 * (raw - range.low) / span);
    ASSERT_EQ(out.at<std::uint8_t>(i / 100, i % 100), expected) << "raw " << raw;
  }
}

TEST(ToneMap, CurvesAreMonotoneAndGammaAndLogLiftDarkValues) {
  const cv::Mat ir = ramp_with_hot_pixels();
  for (ToneCurve curve : {ToneCurve::kLinear, ToneCurve::kGamma, ToneCurve::kLog}) {
    ToneMapOptions options;
    options.curve = curve;
    const cv::Mat out = tone_map(ir, options);
    int previous = -1;
    for (int i = 20; i < 10000; ++i) {  // the ramp, in increasing raw order
      const int value = out.at<std::uint8_t>(i / 100, i % 100);
      ASSERT_GE(value, previous) << to_string(curve) << " not monotone at " << i;
      previous = value;
    }
  }
  ToneMapOptions linear;
  linear.curve = ToneCurve::kLinear;
  ToneMapOptions gamma;
  gamma.curve = ToneCurve::kGamma;  // 2.2
  ToneMapOptions log;  // the default curve
  EXPECT_EQ(log.curve, ToneCurve::kLog);
  const int at = 20 * 100 + 50;  // a dark value, 20% into the ramp
  const int l = tone_map(ir, linear).at<std::uint8_t>(at / 100, at % 100);
  EXPECT_GT(tone_map(ir, gamma).at<std::uint8_t>(at / 100, at % 100), l + 40);
  EXPECT_GT(tone_map(ir, log).at<std::uint8_t>(at / 100, at % 100), l + 40);
}

TEST(ToneMap, ClaheRaisesContrastInDarkRegions) {
  // A smooth random texture, dim on the left half and bright on the right: a global map leaves the left flat.
  cv::Mat ir(200, 200, CV_16UC1);
  for (int v = 0; v < 200; ++v) {
    for (int u = 0; u < 200; ++u) {
      const double texture = 0.5 + 0.4 * std::sin(u / 3.0) * std::sin(v / 3.0);
      ir.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>((u < 100 ? 800 : 20000) * texture);
    }
  }
  ToneMapOptions global;
  global.curve = ToneCurve::kLinear;
  ToneMapOptions local = global;
  local.clahe = true;
  cv::Scalar mean_global, std_global, mean_local, std_local;
  const cv::Rect dark(10, 10, 80, 180);
  cv::meanStdDev(tone_map(ir, global)(dark), mean_global, std_global);
  cv::meanStdDev(tone_map(ir, local)(dark), mean_local, std_local);
  EXPECT_GT(std_local[0], 2.0 * std_global[0]);
}

TEST(ToneMap, ImageOverloadMatchesMatOverload) {
  const cv::Mat ir = ramp_with_hot_pixels();
  const Image<std::uint16_t> image = to_image16(ir);
  const GrayImage out = tone_map(image, ToneMapOptions{});
  const cv::Mat reference = tone_map(ir, ToneMapOptions{});
  EXPECT_EQ(cv::countNonZero(cv_view(out) != reference), 0);
}

TEST(ToneMap, RejectsBadInputAndOptions) {
  EXPECT_THROW(tone_map(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), ToneMapOptions{}), Error);
  ToneMapOptions bad;
  bad.low_percentile = 60;
  bad.high_percentile = 40;
  EXPECT_THROW(tone_map(cv::Mat(10, 10, CV_16UC1, cv::Scalar(5)), bad), Error);
  ToneMapOptions bad_gamma;
  bad_gamma.gamma = 0;
  EXPECT_THROW(bad_gamma.validate(), Error);
  EXPECT_THROW(tone_curve_from_string("sqrt"), Error);
  // An image with no measurement at all is black, not an error.
  EXPECT_EQ(cv::countNonZero(tone_map(cv::Mat(10, 10, CV_16UC1, cv::Scalar(0)), ToneMapOptions{})), 0);
}

// The per-detector defaults against a naive fixed scaling (raw / 256) on 16-bit IR synthesised from real images:
// the default finds keypoints over the whole frame (not only near the image centre, where the illumination is
// strongest) and they repeat between two noise realisations of the same scene at least as well.
TEST(ToneMap, DefaultsBeatFixedScalingOnSyntheticIrFromRealImages) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  if (images.empty()) GTEST_SKIP() << "no shared images";
  for (const std::string detector : {"orb", "surf", "fast", "sift"}) {
    double coverage_default = 0, coverage_fixed = 0, repeat_default = 0, repeat_fixed = 0;
    for (const cv::Mat& albedo : images) {
      const cv::Mat ir_a = testing::synthetic_ir(albedo, cv::Mat(), 11);
      const cv::Mat ir_b = testing::synthetic_ir(albedo, cv::Mat(), 12);
      FeatureConfig config = parse_feature_config(detector + ":max=500");
      const auto extractor = make_feature_extractor(config);
      auto fixed = [](const cv::Mat& ir) {
        cv::Mat out;
        ir.convertTo(out, CV_8U, 1.0 / 256.0);
        return out;
      };
      const Features da = extractor->extract_ir(ir_a), db = extractor->extract_ir(ir_b);
      const Features fa = extractor->extract(fixed(ir_a)), fb = extractor->extract(fixed(ir_b));
      // Coverage: share of the cells of an 8 x 8 grid that hold a keypoint.
      auto coverage = [&](const Features& f) {
        std::set<int> cells;
        for (const cv::KeyPoint& k : f.keypoints) {
          cells.insert(static_cast<int>(k.pt.y * 8 / albedo.rows) * 8 + static_cast<int>(k.pt.x * 8 / albedo.cols));
        }
        return cells.size() / 64.0;
      };
      coverage_default += coverage(da);
      coverage_fixed += coverage(fa);
      const cv::Matx33d identity = cv::Matx33d::eye();
      repeat_default += repeatability(da.keypoints, db.keypoints, identity, albedo.size(), albedo.size(), 2.0).rate();
      repeat_fixed += repeatability(fa.keypoints, fb.keypoints, identity, albedo.size(), albedo.size(), 2.0).rate();
    }
    const double n = static_cast<double>(images.size());
    EXPECT_GT(coverage_default / n, coverage_fixed / n + 0.1) << detector;
    EXPECT_GE(repeat_default / n, repeat_fixed / n - 0.02) << detector;
    EXPECT_GT(coverage_default / n, 0.45) << detector;
  }
}

// The real Azure Kinect IR frame: most of the room lies between 64 and 1024, a mug in front reaches 30000 and 3 %
// of the pixels saturate. A fixed scaling (raw / 256) leaves the room black, so the detectors fire on the mug only;
// the default maps put the measured pixels in the middle of the 8-bit range and the keypoints over the scene, and
// they repeat under a small rotation.
TEST(ToneMap, DefaultsOnARealAzureKinectIrFrame) {
  const testing::TempDir scratch;
  const testing::AzureFrame azure = testing::azure_kinect_frame(scratch.path());
  if (azure.ir16.empty()) {
    if (testing::in_ci()) FAIL() << "Azure Kinect recording missing under CI";
    GTEST_SKIP() << "Azure Kinect recording not found";
  }
  const cv::Mat measured = azure.ir16 > 0;
  auto median_of_measured = [&](const cv::Mat& gray8) {
    std::vector<int> values;
    for (int v = 0; v < gray8.rows; ++v) {
      for (int u = 0; u < gray8.cols; ++u) {
        if (measured.at<std::uint8_t>(v, u)) values.push_back(gray8.at<std::uint8_t>(v, u));
      }
    }
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2), values.end());
    return values[values.size() / 2];
  };
  // Share of the 8 x 8 grid cells holding measured pixels that hold a keypoint.
  std::set<int> measured_cells;
  for (int v = 0; v < measured.rows; ++v) {
    for (int u = 0; u < measured.cols; ++u) {
      if (measured.at<std::uint8_t>(v, u)) measured_cells.insert(v * 8 / measured.rows * 8 + u * 8 / measured.cols);
    }
  }
  auto coverage = [&](const Features& f) {
    std::set<int> cells;
    for (const cv::KeyPoint& k : f.keypoints) {
      cells.insert(static_cast<int>(k.pt.y * 8 / measured.rows) * 8 + static_cast<int>(k.pt.x * 8 / measured.cols));
    }
    return static_cast<double>(cells.size()) / static_cast<double>(measured_cells.size());
  };
  cv::Mat fixed;
  azure.ir16.convertTo(fixed, CV_8U, 1.0 / 256.0);
  EXPECT_LT(median_of_measured(fixed), 5);
  const cv::Matx33d H = rotation_scale_homography({320, 288}, 4, 1.02);
  cv::Mat turned16;
  cv::warpPerspective(azure.ir16, turned16, cv::Mat(H), azure.ir16.size(), cv::INTER_LINEAR);
  // Keypoints on the edge of the measured region (the hexagon of the NFOV mode) are not scene texture.
  cv::Mat mask_a = overlap_mask(azure.ir16.size(), H.inv(), azure.ir16.size(), 8) & measured;
  cv::Mat mask_b = overlap_mask(azure.ir16.size(), H, azure.ir16.size(), 8) & (turned16 > 0);
  cv::erode(mask_a, mask_a, cv::Mat(), cv::Point(-1, -1), 4);
  cv::erode(mask_b, mask_b, cv::Mat(), cv::Point(-1, -1), 4);
  for (const std::string detector : {"harris", "fast", "sift", "surf", "orb", "brisk", "akaze", "kaze"}) {
    SCOPED_TRACE(detector);
    const int median = median_of_measured(tone_map(azure.ir16, default_tone_map(detector)));
    EXPECT_GT(median, 40);
    EXPECT_LT(median, 215);
    const auto extractor = make_feature_extractor(detector + ":max=500");
    const Features a = extractor->extract_ir(azure.ir16, mask_a), b = extractor->extract_ir(turned16, mask_b);
    const Features on_fixed = extractor->extract(fixed, mask_a);
    EXPECT_GT(a.size(), 100u);
    EXPECT_GT(coverage(a), 1.5 * coverage(on_fixed));
    EXPECT_GT(repeatability(a.keypoints, b.keypoints, H, azure.ir16.size(), azure.ir16.size(), 2.0).rate(), 0.45);
  }
}

}  // namespace
}  // namespace recal
