#pragma once
// Exact nearest neighbours between two descriptor sets in one pass over all pairs: for every query row its best and
// second-best train row (for the ratio test), and for every train row its best query row (for the mutual check).

#include <limits>
#include <opencv2/core.hpp>
#include <vector>

namespace recal::detail {

struct NearestTwo {
  int best = -1;  ///< train row, -1 when there is none
  float best_distance = std::numeric_limits<float>::infinity();
  float second_distance = std::numeric_limits<float>::infinity();
};

/// `binary`: CV_8U rows compared by Hamming distance; else CV_32F rows by Euclidean distance. Ties go to the lower
/// index, so results do not depend on num_threads.
void brute_force_nearest(const cv::Mat& query, const cv::Mat& train, bool binary, int num_threads,
                         std::vector<NearestTwo>& forward, std::vector<int>& backward_best);

}  // namespace recal::detail
