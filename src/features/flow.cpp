#include "recal/features/flow.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/video/tracking.hpp>

#include "recal/core/error.hpp"
#include "stopwatch.hpp"

namespace recal {

void FlowOptions::validate() const {
  if (window_px < 3 || window_px % 2 == 0) throw Error("flow: window must be odd and >= 3 px", ErrorKind::kUsage);
  if (pyramid_levels < 0 || pyramid_levels > 8) throw Error("flow: pyramid levels must be 0..8", ErrorKind::kUsage);
  if (max_iterations < 1) throw Error("flow: max_iterations must be >= 1", ErrorKind::kUsage);
  if (!(epsilon_px > 0) || !(min_eigen >= 0)) throw Error("flow: epsilon must be > 0, min_eigen >= 0", ErrorKind::kUsage);
  if (!std::isfinite(max_forward_backward_px)) throw Error("flow: forward-backward threshold must be finite", ErrorKind::kUsage);
}

FlowTracks track_points(const cv::Mat& from, const cv::Mat& to, const std::vector<cv::Point2f>& points,
                        const FlowOptions& options) {
  options.validate();
  if (from.empty() || from.type() != CV_8UC1 || to.type() != CV_8UC1 || from.size() != to.size()) {
    throw Error("flow: need two non-empty 8-bit grey images of the same size", ErrorKind::kBadInput);
  }
  detail::Stopwatch watch;
  FlowTracks tracks;
  const std::size_t n = points.size();
  tracks.points.assign(n, cv::Point2f(0, 0));
  tracks.status.assign(n, TrackStatus::kLost);
  tracks.forward_backward_px.assign(n, std::numeric_limits<float>::quiet_NaN());
  if (n == 0) return tracks;

  const cv::Size window(options.window_px, options.window_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.max_iterations,
                                  options.epsilon_px);
  // The pyramids are built once and shared by the forward and the backward pass.
  std::vector<cv::Mat> pyramid_from, pyramid_to;
  const int levels = std::min(cv::buildOpticalFlowPyramid(from, pyramid_from, window, options.pyramid_levels),
                              cv::buildOpticalFlowPyramid(to, pyramid_to, window, options.pyramid_levels));

  std::vector<cv::Point2f> forward;
  std::vector<std::uint8_t> forward_ok;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(pyramid_from, pyramid_to, points, forward, forward_ok, error, window, levels,
                           criteria, 0, options.min_eigen);
  const bool check = options.max_forward_backward_px > 0;
  std::vector<cv::Point2f> backward;
  std::vector<std::uint8_t> backward_ok;
  if (check) {
    backward = points;  // initial guess for the way back: where the points started
    cv::calcOpticalFlowPyrLK(pyramid_to, pyramid_from, forward, backward, backward_ok, error, window, levels,
                             criteria, cv::OPTFLOW_USE_INITIAL_FLOW, options.min_eigen);
  }
  const auto inside = [&](const cv::Point2f& p) {
    return p.x >= 0 && p.y >= 0 && p.x <= static_cast<float>(to.cols - 1) && p.y <= static_cast<float>(to.rows - 1);
  };
  for (std::size_t i = 0; i < n; ++i) {
    tracks.points[i] = forward[i];
    if (!forward_ok[i] || !inside(forward[i])) continue;
    if (!check) {
      tracks.status[i] = TrackStatus::kTracked;
      ++tracks.tracked;
      continue;
    }
    if (!backward_ok[i]) continue;
    const float fb = static_cast<float>(cv::norm(backward[i] - points[i]));
    tracks.forward_backward_px[i] = fb;
    if (fb <= options.max_forward_backward_px) {
      tracks.status[i] = TrackStatus::kTracked;
      ++tracks.tracked;
    } else {
      tracks.status[i] = TrackStatus::kForwardBackward;
    }
  }
  tracks.time_ms = watch.lap_ms();
  return tracks;
}

}  // namespace recal
