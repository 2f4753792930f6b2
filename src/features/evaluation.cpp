#include "recal/features/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <tuple>

#include "recal/core/pose.hpp"
#include "recal/features/feature_extractor.hpp"

namespace recal {
namespace {

bool inside(cv::Point2d p, cv::Size size) {
  return p.x >= -0.5 && p.y >= -0.5 && p.x < size.width - 0.5 && p.y < size.height - 0.5;
}

}  // namespace

cv::Point2d apply_homography(const cv::Matx33d& H, cv::Point2d p) {
  const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

Repeatability repeatability(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b,
                            const cv::Matx33d& H_b_a, cv::Size size_a, cv::Size size_b, double tolerance_px) {
  Repeatability result;
  const cv::Matx33d H_a_b = H_b_a.inv();
  std::vector<cv::Point2d> mapped_a;  // keypoints of a in the common region, in b's pixels
  for (const cv::KeyPoint& k : a) {
    const cv::Point2d p = apply_homography(H_b_a, k.pt);
    if (inside(p, size_b)) mapped_a.push_back(p);
  }
  std::vector<cv::Point2d> common_b;
  for (const cv::KeyPoint& k : b) {
    if (inside(apply_homography(H_a_b, k.pt), size_a)) common_b.emplace_back(k.pt);
  }
  result.common_a = static_cast<int>(mapped_a.size());
  result.common_b = static_cast<int>(common_b.size());

  // Candidate pairs within the tolerance, assigned greedily from the closest: one-to-one.
  std::vector<std::tuple<double, int, int>> pairs;
  const double t2 = tolerance_px * tolerance_px;
  std::vector<int> order(common_b.size());
  for (std::size_t j = 0; j < common_b.size(); ++j) order[j] = static_cast<int>(j);
  std::sort(order.begin(), order.end(), [&](int l, int r) { return common_b[static_cast<std::size_t>(l)].x < common_b[static_cast<std::size_t>(r)].x; });
  std::vector<double> xs(order.size());
  for (std::size_t j = 0; j < order.size(); ++j) xs[j] = common_b[static_cast<std::size_t>(order[j])].x;
  for (std::size_t i = 0; i < mapped_a.size(); ++i) {
    const cv::Point2d& p = mapped_a[i];
    auto it = std::lower_bound(xs.begin(), xs.end(), p.x - tolerance_px);
    for (; it != xs.end() && *it <= p.x + tolerance_px; ++it) {
      const int j = order[static_cast<std::size_t>(it - xs.begin())];
      const cv::Point2d d = p - common_b[static_cast<std::size_t>(j)];
      const double d2 = d.dot(d);
      if (d2 <= t2) pairs.emplace_back(d2, static_cast<int>(i), j);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> used_a(mapped_a.size(), false), used_b(common_b.size(), false);
  for (const auto& [d2, i, j] : pairs) {
    if (used_a[static_cast<std::size_t>(i)] || used_b[static_cast<std::size_t>(j)]) continue;
    used_a[static_cast<std::size_t>(i)] = used_b[static_cast<std::size_t>(j)] = true;
    ++result.repeated;
  }
  return result;
}

MatchingPrecision matching_precision(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b,
                                     const std::vector<cv::DMatch>& matches, const cv::Matx33d& H_b_a,
                                     double tolerance_px) {
  MatchingPrecision result;
  result.matches = static_cast<int>(matches.size());
  for (const cv::DMatch& m : matches) {
    const cv::Point2d p = apply_homography(H_b_a, a[static_cast<std::size_t>(m.queryIdx)].pt);
    const cv::Point2d d = p - cv::Point2d(b[static_cast<std::size_t>(m.trainIdx)].pt);
    if (d.dot(d) <= tolerance_px * tolerance_px) ++result.correct;
  }
  return result;
}

cv::Matx33d rotation_scale_homography(cv::Point2d center, double angle_deg, double scale) {
  // Image y points down, so a positive angle turns clockwise on screen, as KeyPoint::angle counts.
  const double t = deg_to_rad(angle_deg);
  const double c = scale * std::cos(t), s = scale * std::sin(t);
  // p' = center + S R (p - center)
  return cv::Matx33d(c, -s, center.x - c * center.x + s * center.y,  //
                     s, c, center.y - s * center.x - c * center.y,   //
                     0, 0, 1);
}

cv::Mat overlap_mask(cv::Size size_a, const cv::Matx33d& H_b_a, cv::Size size_b, int margin_px) {
  cv::Mat mask;
  cv::warpPerspective(cv::Mat(size_a, CV_8UC1, cv::Scalar(255)), mask, cv::Mat(H_b_a), size_b, cv::INTER_NEAREST,
                      cv::BORDER_CONSTANT, cv::Scalar(0));
  if (margin_px > 0) {
    // The image border itself counts as outside, so keypoints keep margin_px from it too.
    cv::Mat framed;
    cv::copyMakeBorder(mask, framed, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::erode(framed, framed, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * margin_px + 1, 2 * margin_px + 1)));
    mask = framed(cv::Rect(1, 1, size_b.width, size_b.height)).clone();
  }
  return mask;
}

cv::Mat warp_image(const cv::Mat& image, const cv::Matx33d& H_b_a, cv::Size size) {
  cv::Mat out;
  cv::warpPerspective(image, out, cv::Mat(H_b_a), size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

cv::Mat add_gaussian_noise(const cv::Mat& gray8, double sigma, std::uint64_t seed) {
  cv::Mat noise(gray8.size(), CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  cv::Mat sum;
  gray8.convertTo(sum, CV_32F);
  sum += noise;
  cv::Mat out;
  sum.convertTo(out, CV_8U);
  return out;
}

DistortionScore evaluate_under_distortion(const FeatureExtractor& extractor, const std::vector<cv::Mat>& images,
                                          const std::vector<ImageDistortion>& distortions, double repeat_tolerance_px,
                                          double match_tolerance_px, const MatchOptions& matching) {
  DistortionScore score;
  int n = 0;
  for (const cv::Mat& image : images) {
    for (const ImageDistortion& d : distortions) {
      const cv::Matx33d H = rotation_scale_homography({image.cols / 2.0, image.rows / 2.0}, d.angle_deg, d.scale);
      cv::Mat warped = warp_image(image, H, image.size());
      if (d.noise_sigma > 0) warped = add_gaussian_noise(warped, d.noise_sigma, 7);
      const Features a = extractor.extract(image, overlap_mask(image.size(), H.inv(), image.size(), 8));
      const Features b = extractor.extract(warped, overlap_mask(image.size(), H, image.size(), 8));
      score.keypoints += static_cast<double>(a.size());
      score.repeatability +=
          repeatability(a.keypoints, b.keypoints, H, image.size(), image.size(), repeat_tolerance_px).rate();
      const MatchingPrecision p =
          matching_precision(a.keypoints, b.keypoints, match_features(a, b, matching), H, match_tolerance_px);
      score.precision += p.precision();
      score.correct += p.correct;
      ++n;
    }
  }
  if (n > 0) {
    score.keypoints /= n;
    score.repeatability /= n;
    score.precision /= n;
    score.correct /= n;
  }
  return score;
}

}  // namespace recal
