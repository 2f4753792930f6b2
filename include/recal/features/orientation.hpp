#pragma once
// Orientation of corner keypoints by the intensity centroid (Rosin 1999, as ORB uses it: Rublee et al. 2011,
// eqs. 1-3): m_pq = sum over a disc of radius r of x^p y^q I(x, y), theta = atan2(m01, m10).

#include <opencv2/core.hpp>
#include <vector>

namespace recal {

/// Sets KeyPoint::angle [deg, 0..360, clockwise on screen] of each keypoint from the intensity centroid of the disc
/// of `radius_px` around it in `gray8` (CV_8UC1); pixels outside the image are left out.
void assign_intensity_centroid_orientation(const cv::Mat& gray8, std::vector<cv::KeyPoint>& keypoints,
                                           int radius_px = 15);

}  // namespace recal
