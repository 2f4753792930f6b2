#include "recal/features/orientation.hpp"

#include <cmath>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal {

void assign_intensity_centroid_orientation(const cv::Mat& gray8, std::vector<cv::KeyPoint>& keypoints, int radius_px) {
  if (gray8.empty() || gray8.type() != CV_8UC1) {
    throw Error("orientation: expected a non-empty 8-bit single-channel image", ErrorKind::kBadInput);
  }
  if (radius_px < 1) throw Error("orientation: radius must be >= 1 px", ErrorKind::kUsage);
  const int r2 = radius_px * radius_px;
  for (cv::KeyPoint& kp : keypoints) {
    const int cu = static_cast<int>(std::lround(kp.pt.x)), cv_ = static_cast<int>(std::lround(kp.pt.y));
    double m10 = 0, m01 = 0;  // eq. (1), moments about the keypoint
    for (int dy = -radius_px; dy <= radius_px; ++dy) {
      const int y = cv_ + dy;
      if (y < 0 || y >= gray8.rows) continue;
      const std::uint8_t* row = gray8.ptr<std::uint8_t>(y);
      for (int dx = -radius_px; dx <= radius_px; ++dx) {
        const int x = cu + dx;
        if (x < 0 || x >= gray8.cols || dx * dx + dy * dy > r2) continue;
        m10 += dx * static_cast<double>(row[x]);
        m01 += dy * static_cast<double>(row[x]);
      }
    }
    double degrees = rad_to_deg(std::atan2(m01, m10));  // eq. (3)
    if (degrees < 0) degrees += 360.0;
    kp.angle = static_cast<float>(degrees >= 360.0 ? degrees - 360.0 : degrees);
  }
}

}  // namespace recal
