#include "recal/features/matching.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include "brute_force.hpp"
#include "recal/core/error.hpp"

namespace recal {
namespace {

// Seeds OpenCV's per-thread RNG (which FLANN's index construction draws from) for the lifetime of the object.
class ScopedRngSeed {
 public:
  explicit ScopedRngSeed(std::uint64_t seed) : saved_(cv::theRNG()) { cv::theRNG() = cv::RNG(seed); }
  ~ScopedRngSeed() { cv::theRNG() = saved_; }
  ScopedRngSeed(const ScopedRngSeed&) = delete;
  ScopedRngSeed& operator=(const ScopedRngSeed&) = delete;

 private:
  cv::RNG saved_;
};

cv::Ptr<cv::DescriptorMatcher> make_flann(const Features& features, const MatchOptions& options) {
  if (features.kind == DescriptorKind::kBinary) {
    return cv::makePtr<cv::FlannBasedMatcher>(
        cv::makePtr<cv::flann::LshIndexParams>(options.lsh_tables, options.lsh_key_bits, options.lsh_multi_probe),
        cv::makePtr<cv::flann::SearchParams>(options.flann_checks));
  }
  return cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::KDTreeIndexParams>(options.kd_trees),
                                            cv::makePtr<cv::flann::SearchParams>(options.flann_checks));
}

// FLANN's k nearest train descriptors of every query row (k = 2 for the ratio test). An LSH query can come back
// with fewer than k when its buckets are nearly empty.
std::vector<std::vector<cv::DMatch>> flann_knn(const Features& query, const Features& train, int k,
                                         const MatchOptions& options) {
  std::vector<std::vector<cv::DMatch>> result;
  const ScopedRngSeed seed(options.seed);
  const cv::Ptr<cv::DescriptorMatcher> matcher = make_flann(train, options);
  matcher->knnMatch(query.descriptors, train.descriptors, result, std::min(k, train.descriptors.rows));
  result.resize(static_cast<std::size_t>(query.descriptors.rows));
  return result;
}

}  // namespace

void MatchOptions::validate() const {
  if (!std::isfinite(ratio)) throw Error("matching: ratio must be finite", ErrorKind::kUsage);
  if (!(max_distance >= 0)) throw Error("matching: max_distance must be >= 0", ErrorKind::kUsage);
  if (num_threads < 1) throw Error("matching: num_threads must be >= 1", ErrorKind::kUsage);
  if (lsh_tables < 1 || lsh_key_bits < 1 || lsh_key_bits > 32 || lsh_multi_probe < 0 || kd_trees < 1 ||
      flann_checks < 1) {
    throw Error("matching: FLANN parameters out of range", ErrorKind::kUsage);
  }
}

std::vector<cv::DMatch> match_features(const Features& query, const Features& train, const MatchOptions& options) {
  options.validate();
  if (query.kind == DescriptorKind::kNone || train.kind == DescriptorKind::kNone) {
    throw Error("matching: features without descriptors cannot be matched", ErrorKind::kUsage);
  }
  if (query.kind != train.kind) throw Error("matching: binary and float descriptors cannot be compared", ErrorKind::kUsage);
  if (query.descriptors.rows == 0 || train.descriptors.rows == 0) return {};
  if (query.descriptors.cols != train.descriptors.cols || query.descriptors.type() != train.descriptors.type()) {
    throw Error("matching: descriptors of different lengths (" + std::to_string(query.descriptors.cols) + " and " +
                    std::to_string(train.descriptors.cols) + ")",
                ErrorKind::kUsage);
  }
  const bool ratio_test = options.ratio > 0 && options.ratio < 1;
  // Nearest and second nearest train row per query row, nearest query row per train row.
  std::vector<detail::NearestTwo> forward;
  std::vector<int> best_query_of_train;
  if (options.matcher == MatcherType::kBruteForce) {
    detail::brute_force_nearest(query.descriptors, train.descriptors, query.kind == DescriptorKind::kBinary,
                                options.num_threads, forward, best_query_of_train);
  } else {
    const std::vector<std::vector<cv::DMatch>> knn_forward = flann_knn(query, train, ratio_test ? 2 : 1, options);
    forward.resize(knn_forward.size());
    for (std::size_t q = 0; q < knn_forward.size(); ++q) {
      const std::vector<cv::DMatch>& c = knn_forward[q];
      if (c.empty()) continue;
      forward[q].best = c[0].trainIdx;
      forward[q].best_distance = c[0].distance;
      // With no second neighbour (one train row, or a sparse LSH bucket) there is nothing to be confused with.
      if (c.size() > 1) forward[q].second_distance = c[1].distance;
    }
    if (options.mutual) {
      const std::vector<std::vector<cv::DMatch>> backward = flann_knn(train, query, 1, options);
      best_query_of_train.assign(backward.size(), -1);
      for (std::size_t t = 0; t < backward.size(); ++t) {
        if (!backward[t].empty()) best_query_of_train[t] = backward[t][0].trainIdx;
      }
    }
  }

  std::vector<cv::DMatch> matches;
  for (std::size_t q = 0; q < forward.size(); ++q) {
    const detail::NearestTwo& f = forward[q];
    if (f.best < 0 || f.best_distance > options.max_distance) continue;
    if (ratio_test && !(f.best_distance < options.ratio * f.second_distance)) continue;
    if (options.mutual && best_query_of_train[static_cast<std::size_t>(f.best)] != static_cast<int>(q)) continue;
    matches.emplace_back(static_cast<int>(q), f.best, f.best_distance);
  }
  return matches;
}

std::string to_string(MatcherType type) { return type == MatcherType::kFlann ? "flann" : "bf"; }

MatcherType matcher_type_from_string(const std::string& name) {
  if (name == "bf" || name == "brute-force" || name == "bruteforce") return MatcherType::kBruteForce;
  if (name == "flann") return MatcherType::kFlann;
  throw Error("matching: unknown matcher '" + name + "' (bf, flann)", ErrorKind::kUsage);
}

}  // namespace recal
