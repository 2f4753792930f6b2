#pragma once
// Descriptor matching between two feature sets: brute force or FLANN (Muja & Lowe 2009) - Hamming distance for
// binary descriptors through an LSH index, Euclidean for float descriptors through randomised kd-trees - with
// Lowe's ratio test (Lowe 2004, sec. 7.1) and a mutual (cross) check.
//
// A match's queryIdx indexes `query`, trainIdx indexes `train`, distance is the descriptor distance (Hamming bits or
// L2). Results are ordered by queryIdx. Brute force is exact and deterministic (recal's own single pass over all
// pairs, with the POPCNT instruction where the CPU has it; ties go to the lower index); FLANN is approximate, and its
// randomised index is seeded from MatchOptions::seed through OpenCV's per-thread RNG (restored afterwards), so it
// is reproducible too.
// Thread-safety: a free function; safe to call concurrently.

#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "recal/features/features.hpp"

namespace recal {

enum class MatcherType { kBruteForce, kFlann };

struct MatchOptions {
  MatcherType matcher = MatcherType::kBruteForce;
  /// Lowe's ratio test: keep the best match only if its distance < ratio x the second best. Outside (0, 1): off.
  double ratio = 0.8;
  /// Keep a match only if the query is also the train descriptor's best match in the query set.
  bool mutual = true;
  /// Drop matches with a larger distance (descriptor units); infinity: no limit.
  double max_distance = std::numeric_limits<double>::infinity();
  // FLANN index: LSH for binary (Muja & Lowe's defaults for ORB-like codes), kd-trees for float descriptors.
  int lsh_tables = 12;
  int lsh_key_bits = 20;
  int lsh_multi_probe = 2;
  int kd_trees = 4;
  int flann_checks = 64;  ///< leaves visited per query
  std::uint64_t seed = 1;
  int num_threads = 1;  ///< brute force only (FLANN runs on the calling thread); results do not depend on it

  /// Throws recal::Error (kUsage) for out-of-range values.
  void validate() const;
};

/// Matches `query` against `train`. Both must have the same descriptor kind and width; either may be empty (no
/// matches). Throws recal::Error (kUsage) when the descriptors cannot be compared.
std::vector<cv::DMatch> match_features(const Features& query, const Features& train, const MatchOptions& options = {});

std::string to_string(MatcherType type);
/// "bf" (or "brute-force") and "flann"; throws recal::Error (kUsage) otherwise.
MatcherType matcher_type_from_string(const std::string& name);

}  // namespace recal
