#include "recal/registration/ransac.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "recal/core/error.hpp"
#include "recal/registration/umeyama.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal {

namespace {

// Uniform integer in [0, n), n >= 1, without the implementation-defined algorithm of
// std::uniform_int_distribution: reject the lowest 2^64 mod n raw values, so the accepted range is a whole
// number of copies of [0, n).
std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t reject_below = (0 - n) % n;  // = 2^64 mod n
  std::uint64_t x = rng();
  while (x < reject_below) x = rng();
  return x % n;
}

// Distance of a from the line through b and c [m]; 0 when b and c coincide.
double distance_to_line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d bc = c - b;
  const double length = bc.norm();
  if (!(length > 0)) return 0;
  return bc.cross(a - b).norm() / length;
}

// Smallest altitude of the triangle (p0, p1, p2) [m]; it is also at most its shortest edge.
double triangle_spread(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  return std::min({distance_to_line(p0, p1, p2), distance_to_line(p1, p2, p0), distance_to_line(p2, p0, p1)});
}

void check_options(const RansacOptions& o) {
  auto fail = [](const std::string& what) { throw Error("ransac_pose: " + what, ErrorKind::kUsage); };
  if (!(o.inlier_threshold_m > 0) || !std::isfinite(o.inlier_threshold_m)) {
    fail("inlier_threshold_m must be positive and finite");
  }
  if (!(o.edge_length_tolerance > 0)) fail("edge_length_tolerance must be positive");
  if (!(o.min_sample_spread_m >= 0)) fail("min_sample_spread_m must be >= 0");
  if (o.max_iterations < 1) fail("max_iterations must be >= 1");
  if (!(o.confidence > 0 && o.confidence < 1)) fail("confidence must lie in (0, 1)");
  if (o.min_inliers < 3) fail("min_inliers must be >= 3");
  if (o.refinement_rounds < 1) fail("refinement_rounds must be >= 1");
  if (!(o.max_false_alarms >= 0)) fail("max_false_alarms must be >= 0");
}

// Draws needed so that an all-inlier sample of 3 was seen with probability `confidence` at inlier ratio w:
// N = log(1 - p) / log(1 - w^3) (Fischler & Bolles 1981, sec. II-B).
long long adaptive_iterations(double inlier_ratio, double confidence, int max_iterations) {
  const double w3 = inlier_ratio * inlier_ratio * inlier_ratio;
  if (!(w3 > 0)) return max_iterations;
  if (w3 >= 1) return 1;
  const double n = std::log(1 - confidence) / std::log1p(-w3);
  if (!(n < max_iterations)) return max_iterations;
  return std::max(1LL, static_cast<long long>(std::ceil(n)));
}

struct Hypothesis {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  std::size_t inliers = 0;
  double inlier_sse = 0;                               // sum of r^2 over the inliers [m^2]
  double cost = std::numeric_limits<double>::infinity();  // MSAC cost [m^2]

  bool better_than(const Hypothesis& other) const { return cost < other.cost; }
};

class Scorer {
 public:
  Scorer(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target, double threshold)
      : source_(source), target_(target), threshold_sq_(threshold * threshold) {}

  // MSAC (Torr & Zisserman 2000, eq. (4)): cost = sum_i min(r_i^2, threshold^2), so that among poses with the
  // same number of inliers the tighter fit wins. When `inliers` is given it receives the inlier indices.
  void score(Hypothesis& h, std::vector<std::uint32_t>* inliers = nullptr) const {
    const Eigen::Matrix3d R = h.T.linear();
    const Eigen::Vector3d t = h.T.translation();
    if (inliers) inliers->clear();
    h.inliers = 0;
    h.inlier_sse = 0;
    for (std::size_t i = 0; i < source_.size(); ++i) {
      const double r2 = (R * source_[i] + t - target_[i]).squaredNorm();
      if (r2 < threshold_sq_) {  // false for NaN
        ++h.inliers;
        h.inlier_sse += r2;
        if (inliers) inliers->push_back(static_cast<std::uint32_t>(i));
      }
    }
    h.cost = h.inlier_sse + static_cast<double>(source_.size() - h.inliers) * threshold_sq_;
  }

  bool solve(const std::vector<std::uint32_t>& inliers, Eigen::Isometry3d& T) const {
    UmeyamaAccumulator accumulator;
    for (const std::uint32_t i : inliers) accumulator.add(source_[i], target_[i]);
    return accumulator.solve(T);
  }

 private:
  const std::vector<Eigen::Vector3d>& source_;
  const std::vector<Eigen::Vector3d>& target_;
  double threshold_sq_;
};

// log10 of P(X >= m) for X ~ Poisson(lambda): the terms e^-lambda lambda^x / x! summed from x = m in log space
// until they no longer count (they fall off geometrically once x > lambda).
double log10_poisson_tail(double lambda, double m) {
  if (m <= 0) return 0;
  if (!(lambda > 0)) return -std::numeric_limits<double>::infinity();
  if (m <= lambda) return 0;  // the tail is then above ~0.4: call it certain, which only makes the check stricter
  double log_sum = -std::numeric_limits<double>::infinity();
  for (double x = m; x < m + 1000; x += 1) {
    // lgamma_r, not std::lgamma: glibc's lgamma writes the sign to the global signgam, a data race when several
    // threads run RANSAC at once (found by ThreadSanitizer).
    int sign = 0;
    const double log_term = -lambda + x * std::log(lambda) - ::lgamma_r(x + 1, &sign);
    const double hi = std::max(log_sum, log_term), lo = std::min(log_sum, log_term);
    log_sum = hi + std::log1p(std::exp(lo - hi));
    if (log_term < log_sum - 40) break;  // below 1e-17 of the sum
  }
  return std::min(0.0, log_sum / std::log(10.0));
}

// The a-contrario significance of a consensus (after Moisan & Stival 2004): if the matches were pairs of unrelated
// points, match i would agree with T by chance with probability p_i = c_i / M, c_i being the number of the M target
// points within the threshold of T s_i. Its inlier count would then be about Poisson(lambda = sum p_i), and the
// expected number of consensus sets as large as the one found among `tests` scored hypotheses is
// NFA = tests x P(X >= inliers - 3) (the 3 sample pairs agree by construction).
void significance(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                  const Eigen::Isometry3d& T, double threshold, std::size_t inliers, int tests,
                  RansacResult& result) {
  std::vector<Eigen::Vector3f> target_f(target.size());
  for (std::size_t i = 0; i < target.size(); ++i) target_f[i] = target[i].cast<float>();
  const KdTree tree(target_f);
  std::vector<Neighbor> hits;
  double lambda = 0;
  for (const Eigen::Vector3d& s : source) {
    const Eigen::Vector3f q = (T * s).cast<float>();
    if (q.allFinite()) lambda += static_cast<double>(tree.radius(q, static_cast<float>(threshold), hits, false));
  }
  lambda /= static_cast<double>(source.size());
  result.chance_inliers = lambda;
  result.log10_false_alarms = std::log10(static_cast<double>(std::max(1, tests))) +
                              log10_poisson_tail(lambda, static_cast<double>(inliers) - 3);
}

}  // namespace

RansacResult ransac_pose(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                         const RansacOptions& options) {
  if (source.size() != target.size()) {
    throw Error("ransac_pose: " + std::to_string(source.size()) + " source points but " +
                    std::to_string(target.size()) + " target points",
                ErrorKind::kUsage);
  }
  if (source.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw Error("ransac_pose: too many correspondences", ErrorKind::kUsage);
  }
  check_options(options);

  RansacResult result;
  const std::size_t n = source.size();
  if (n < 3 || n < static_cast<std::size_t>(options.min_inliers)) return result;

  const Scorer scorer(source, target, options.inlier_threshold_m);
  const double edge_tolerance = options.edge_length_tolerance * options.inlier_threshold_m;
  std::mt19937_64 rng(options.seed);

  Hypothesis best;
  std::vector<std::uint32_t> inliers, scratch;
  inliers.reserve(n);
  scratch.reserve(n);
  long long needed = options.max_iterations;

  // Least squares on the inliers of `h`, re-collected with each refined pose, while the cost keeps dropping
  // (local optimisation, Chum et al. 2003).
  auto refine = [&](Hypothesis& h) {
    scorer.score(h, &inliers);
    for (int round = 0; round < options.refinement_rounds; ++round) {
      Hypothesis refined;
      if (!scorer.solve(inliers, refined.T)) break;
      scorer.score(refined, &scratch);
      if (!refined.better_than(h)) break;
      h = refined;
      inliers.swap(scratch);
    }
  };

  for (long long iteration = 0; iteration < needed; ++iteration) {
    result.iterations = static_cast<int>(iteration + 1);
    std::size_t idx[3];
    idx[0] = uniform_below(rng, n);
    do {
      idx[1] = uniform_below(rng, n);
    } while (idx[1] == idx[0]);
    do {
      idx[2] = uniform_below(rng, n);
    } while (idx[2] == idx[0] || idx[2] == idx[1]);

    // A rigid motion preserves distances: each edge must have the same length in both clouds (written so that a
    // NaN fails the test).
    bool consistent = true;
    for (int e = 0; e < 3 && consistent; ++e) {
      const std::size_t a = idx[e], b = idx[(e + 1) % 3];
      const double difference = (source[a] - source[b]).norm() - (target[a] - target[b]).norm();
      consistent = std::abs(difference) <= edge_tolerance;
    }
    if (!consistent) continue;
    if (!(triangle_spread(source[idx[0]], source[idx[1]], source[idx[2]]) >= options.min_sample_spread_m) ||
        !(triangle_spread(target[idx[0]], target[idx[1]], target[idx[2]]) >= options.min_sample_spread_m)) {
      continue;
    }

    UmeyamaAccumulator minimal;
    for (const std::size_t i : idx) minimal.add(source[i], target[i]);
    Hypothesis h;
    if (!minimal.solve(h.T)) continue;
    ++result.hypotheses;
    scorer.score(h);
    if (!h.better_than(best)) continue;

    refine(h);
    if (h.better_than(best)) best = h;
    needed = std::min<long long>(needed, adaptive_iterations(static_cast<double>(best.inliers) / n,
                                                             options.confidence, options.max_iterations));
  }

  if (best.inliers < static_cast<std::size_t>(options.min_inliers)) return result;
  if (options.max_false_alarms > 0) {
    significance(source, target, best.T, options.inlier_threshold_m, best.inliers, result.hypotheses, result);
    if (!(result.log10_false_alarms <= std::log10(options.max_false_alarms))) return result;
  }
  scorer.score(best, &result.inliers);
  result.success = true;
  result.T_target_source = best.T;
  result.inlier_rmse_m = std::sqrt(best.inlier_sse / static_cast<double>(best.inliers));
  return result;
}

}  // namespace recal
