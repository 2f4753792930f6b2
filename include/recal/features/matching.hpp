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
#include "recal/features/keypoint_options.hpp"

namespace recal {

/// Matches `query` against `train`. Both must have the same descriptor kind and width; either may be empty (no
/// matches). Throws recal::Error (kUsage) when the descriptors cannot be compared.
std::vector<cv::DMatch> match_features(const Features& query, const Features& train, const MatchOptions& options = {});

std::string to_string(MatcherType type);
/// "bf" (or "brute-force") and "flann"; throws recal::Error (kUsage) otherwise.
MatcherType matcher_type_from_string(const std::string& name);

}  // namespace recal
