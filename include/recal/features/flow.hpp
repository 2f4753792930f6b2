#pragma once
// Tracking keypoints from one image into another with pyramidal Lucas-Kanade optical flow (Lucas & Kanade 1981;
// Bouguet's pyramidal form, cv::calcOpticalFlowPyrLK), checked forward-backward (Kalal et al. 2010): a point is
// tracked from the first image into the second and back, and kept only when it returns within a threshold of where
// it started.
//
// Images are 8-bit grey of the same size (tone-map IR first). Thread-safety: a free function; OpenCV's pool.

#include <opencv2/core.hpp>
#include <vector>

#include "recal/features/keypoint_options.hpp"

namespace recal {

/// Why a point was or was not tracked.
enum class TrackStatus : std::uint8_t {
  kTracked,          ///< followed forward and back within the threshold
  kLost,             ///< LK failed (left the image, no texture, no convergence)
  kForwardBackward,  ///< the backward track returned too far from the start
};

struct FlowTracks {
  std::vector<cv::Point2f> points;       ///< position in the second image (meaningful where tracked)
  std::vector<TrackStatus> status;       ///< one per input point
  std::vector<float> forward_backward_px;  ///< distance start -> forward -> back [px] (NaN where lost)
  int tracked = 0;                       ///< count of kTracked
  double time_ms = 0;
};

/// Tracks `points` (pixels of `from`) into `to`. Throws recal::Error (kBadInput) for images that are not 8-bit grey
/// of one size.
FlowTracks track_points(const cv::Mat& from, const cv::Mat& to, const std::vector<cv::Point2f>& points,
                        const FlowOptions& options = {});

}  // namespace recal
