#include "recal/features/features.hpp"

#include <algorithm>
#include <numeric>

namespace recal {

std::vector<cv::Point2f> Features::points() const {
  std::vector<cv::Point2f> out;
  out.reserve(keypoints.size());
  for (const cv::KeyPoint& k : keypoints) out.push_back(k.pt);
  return out;
}

Features Features::subset(const std::vector<int>& indices) const {
  Features out;
  out.kind = kind;
  out.timings = timings;
  out.keypoints.reserve(indices.size());
  if (!descriptors.empty()) out.descriptors.create(static_cast<int>(indices.size()), descriptors.cols, descriptors.type());
  for (std::size_t r = 0; r < indices.size(); ++r) {
    out.keypoints.push_back(keypoints[static_cast<std::size_t>(indices[r])]);
    if (!descriptors.empty()) descriptors.row(indices[r]).copyTo(out.descriptors.row(static_cast<int>(r)));
  }
  return out;
}

std::vector<int> strongest_indices(const std::vector<cv::KeyPoint>& keypoints, int max_count) {
  std::vector<int> order(keypoints.size());
  std::iota(order.begin(), order.end(), 0);
  auto stronger = [&](int a, int b) {
    const cv::KeyPoint& ka = keypoints[static_cast<std::size_t>(a)];
    const cv::KeyPoint& kb = keypoints[static_cast<std::size_t>(b)];
    if (ka.response != kb.response) return ka.response > kb.response;
    if (ka.pt.y != kb.pt.y) return ka.pt.y < kb.pt.y;
    if (ka.pt.x != kb.pt.x) return ka.pt.x < kb.pt.x;
    return a < b;
  };
  if (max_count > 0 && static_cast<std::size_t>(max_count) < order.size()) {
    // `stronger` is a strict total order (the index breaks every tie), so selecting the max_count strongest in
    // linear time and sorting only those gives the same list as a partial sort; FAST finds thousands of corners
    // on an IR frame, of which the first 1000 are kept.
    std::nth_element(order.begin(), order.begin() + max_count, order.end(), stronger);
    order.resize(static_cast<std::size_t>(max_count));
  }
  std::sort(order.begin(), order.end(), stronger);
  return order;
}

void retain_strongest(Features& features, int max_count) {
  if (max_count <= 0 || features.size() <= static_cast<std::size_t>(max_count)) return;
  const FeatureTimings timings = features.timings;
  features = features.subset(strongest_indices(features.keypoints, max_count));
  features.timings = timings;
}

}  // namespace recal
