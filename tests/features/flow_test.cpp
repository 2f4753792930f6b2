#include "recal/features/flow.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "feature_test_images.hpp"
#include "recal/core/error.hpp"
#include "recal/features/evaluation.hpp"
#include "recal/features/feature_extractor.hpp"

namespace recal {
namespace {

TEST(Flow, TracksAKnownSubPixelMotionOfARealImage) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  if (images.empty()) GTEST_SKIP() << "no shared images";
  const cv::Mat& image = images.front();
  // A small rotation + shift, the kind of motion a bumped camera sees.
  cv::Matx33d H = rotation_scale_homography({256, 212}, 1.5, 1.0);
  H(0, 2) += 6.3;
  H(1, 2) -= 3.7;
  const cv::Mat moved = warp_image(image, H, image.size());
  const Features f = make_feature_extractor("fast:max=300")->extract(image);
  const FlowTracks tracks = track_points(image, moved, f.points());
  ASSERT_EQ(tracks.status.size(), f.size());
  EXPECT_GT(tracks.tracked, 0.85 * f.size());
  double error = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (tracks.status[i] != TrackStatus::kTracked) continue;
    error += cv::norm(cv::Point2d(tracks.points[i]) - apply_homography(H, f.keypoints[i].pt));
    EXPECT_LE(tracks.forward_backward_px[i], 1.0f);
  }
  EXPECT_LT(error / tracks.tracked, 0.15) << "mean tracking error [px]";
  EXPECT_GT(tracks.time_ms, 0.0);
}

TEST(Flow, ForwardBackwardCheckRejectsPointsThatCannotBeFollowed) {
  const std::vector<cv::Mat> images = testing::real_test_images();
  if (images.empty()) GTEST_SKIP() << "no shared images";
  const cv::Mat& image = images.front();
  // The right half of the second image is replaced by unrelated texture: tracks there must not survive.
  cv::Mat moved = image.clone();
  cv::Mat noise(image.rows, image.cols / 2, CV_8UC1);
  cv::RNG rng(2);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  noise.copyTo(moved(cv::Rect(image.cols / 2, 0, image.cols / 2, image.rows)));
  const Features f = make_feature_extractor("fast:max=400")->extract(image);
  FlowOptions options;
  const FlowTracks checked = track_points(image, moved, f.points(), options);
  int right = 0, right_tracked = 0, left = 0, left_tracked = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const bool tracked = checked.status[i] == TrackStatus::kTracked;
    if (f.keypoints[i].pt.x > image.cols / 2 + 15) {
      ++right;
      right_tracked += tracked;
    } else if (f.keypoints[i].pt.x < image.cols / 2 - 15) {
      ++left;
      left_tracked += tracked;
    }
  }
  ASSERT_GT(right, 20);
  EXPECT_LT(right_tracked, 0.1 * right);
  EXPECT_GT(left_tracked, 0.9 * left);
  options.max_forward_backward_px = 0;  // check off: LK alone keeps more of the wrong tracks
  const FlowTracks unchecked = track_points(image, moved, f.points(), options);
  EXPECT_GE(unchecked.tracked, checked.tracked);
}

TEST(Flow, EmptyAndBadInput) {
  const cv::Mat a(50, 50, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(track_points(a, a, {}).tracked, 0);
  EXPECT_THROW(track_points(a, cv::Mat(40, 50, CV_8UC1), {cv::Point2f(1, 1)}), Error);
  EXPECT_THROW(track_points(a, cv::Mat(50, 50, CV_16UC1), {cv::Point2f(1, 1)}), Error);
  FlowOptions bad;
  bad.window_px = 20;
  EXPECT_THROW(track_points(a, a, {cv::Point2f(1, 1)}, bad), Error);
  // A point on a flat image cannot be tracked (no texture): lost, not an exception.
  const FlowTracks flat = track_points(a, a, {cv::Point2f(25, 25)});
  EXPECT_EQ(flat.status[0], TrackStatus::kLost);
}

}  // namespace
}  // namespace recal
