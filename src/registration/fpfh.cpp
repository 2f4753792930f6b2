#include "recal/registration/fpfh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal {

namespace {

using Histogram = Eigen::Matrix<float, kFpfhDims, 1>;

// Bin of `value` in [lo, hi] split into kFpfhBinsPerAngle equal bins; the ends fall into the outer bins. An odd
// count puts the flat-surface value 0 in the middle of a bin, away from bin edges where noise would split it.
int bin_of(float value, float lo, float hi) {
  const int b = static_cast<int>(std::floor((value - lo) / (hi - lo) * static_cast<float>(kFpfhBinsPerAngle)));
  return std::clamp(b, 0, kFpfhBinsPerAngle - 1);
}

// Scales each 11-bin block to sum to 100 (a block summing to 0 stays 0).
void normalise_blocks(Eigen::Ref<Histogram> h) {
  for (int block = 0; block < 3; ++block) {
    auto part = h.segment<kFpfhBinsPerAngle>(block * kFpfhBinsPerAngle);
    const float sum = part.sum();
    if (sum > 0) part *= 100.0f / sum;
  }
}

void check_options(const FpfhOptions& o) {
  if (!(o.radius_m > 0) || !std::isfinite(o.radius_m)) {
    throw Error("compute_fpfh: radius_m must be positive and finite", ErrorKind::kUsage);
  }
  if (o.max_neighbors < 0) throw Error("compute_fpfh: max_neighbors must be >= 0", ErrorKind::kUsage);
  if (o.min_neighbors < 1) throw Error("compute_fpfh: min_neighbors must be >= 1", ErrorKind::kUsage);
  if (o.num_threads < 1) throw Error("compute_fpfh: num_threads must be >= 1", ErrorKind::kUsage);
}

}  // namespace

bool pair_feature(const Eigen::Vector3f& p_a, const Eigen::Vector3f& n_a, const Eigen::Vector3f& p_b,
                  const Eigen::Vector3f& n_b, PairFeature& out) {
  const Eigen::Vector3f ab = p_b - p_a;
  const float distance = ab.norm();
  if (!(distance > 0)) return false;
  const Eigen::Vector3f d_ab = ab / distance;
  // Source = the point whose normal is closer in angle to the direction towards the other point (Rusu et al. 2009,
  // sec. III): cos(n_a, d_ab) >= cos(n_b, d_ba) with d_ba = -d_ab.
  const bool a_is_source = n_a.dot(d_ab) >= -n_b.dot(d_ab);
  const Eigen::Vector3f& n_s = a_is_source ? n_a : n_b;
  const Eigen::Vector3f& n_t = a_is_source ? n_b : n_a;
  const Eigen::Vector3f d = a_is_source ? d_ab : Eigen::Vector3f(-d_ab);
  // Darboux frame (u, v, w).
  const Eigen::Vector3f& u = n_s;
  Eigen::Vector3f v = u.cross(d);
  const float v_norm = v.norm();
  if (!(v_norm > 1e-6f)) return false;
  v /= v_norm;
  const Eigen::Vector3f w = u.cross(v);
  out.alpha = v.dot(n_t);
  out.phi = u.dot(d);
  out.theta = std::atan2(w.dot(n_t), u.dot(n_t));
  out.distance_m = distance;
  return true;
}

std::size_t FpfhFeatures::count_valid() const {
  return static_cast<std::size_t>(std::count(valid.begin(), valid.end(), std::uint8_t{1}));
}

FpfhFeatures compute_fpfh(const PointCloud& cloud, const FpfhOptions& options) {
  check_options(options);
  cloud.check_consistent("compute_fpfh");
  if (!cloud.has_normals()) {
    throw Error("compute_fpfh: the cloud has no normals (estimate them first)", ErrorKind::kUsage);
  }
  const std::size_t n = cloud.size();
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw Error("compute_fpfh: cloud too large", ErrorKind::kUsage);
  }

  // Only points with a position and a normal take part; the tree skips the others (NaN).
  std::vector<Eigen::Vector3f> usable(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  for (std::size_t i = 0; i < n; ++i) {
    if (cloud.is_valid(i) && cloud.points[i].allFinite() && cloud.normals[i].allFinite()) usable[i] = cloud.points[i];
  }
  const KdTree tree(usable);

  // Neighbour lists (closest first, self removed) are kept for the second pass.
  std::vector<std::vector<Neighbor>> neighbors(n);
  Eigen::MatrixXf spfh = Eigen::MatrixXf::Zero(kFpfhDims, static_cast<Eigen::Index>(n));
  std::vector<std::uint8_t> spfh_valid(n, 0);
  const int count = static_cast<int>(n);
  // Threads only pay off past a few hundred points (each costs microseconds); below, they only add start-up cost.
  const bool parallel = options.num_threads > 1 && count >= 512;
  const float kPiF = static_cast<float>(kPi);

#pragma omp parallel for num_threads(options.num_threads) schedule(dynamic, 32) if (parallel)
  for (int ii = 0; ii < count; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (!usable[i].allFinite()) continue;
    std::vector<Neighbor>& list = neighbors[i];
    tree.radius(usable[i], options.radius_m, list, true);
    list.erase(std::remove_if(list.begin(), list.end(), [&](const Neighbor& nb) { return nb.index == i; }),
               list.end());
    if (options.max_neighbors > 0 && list.size() > static_cast<std::size_t>(options.max_neighbors)) {
      list.resize(static_cast<std::size_t>(options.max_neighbors));
    }
    if (list.size() < static_cast<std::size_t>(options.min_neighbors)) continue;

    Histogram h = Histogram::Zero();
    int pairs = 0;
    for (const Neighbor& nb : list) {
      PairFeature f;
      if (!pair_feature(cloud.points[i], cloud.normals[i], cloud.points[nb.index], cloud.normals[nb.index], f)) {
        continue;
      }
      h(bin_of(f.alpha, -1, 1)) += 1;
      h(kFpfhBinsPerAngle + bin_of(f.phi, -1, 1)) += 1;
      h(2 * kFpfhBinsPerAngle + bin_of(f.theta, -kPiF, kPiF)) += 1;
      ++pairs;
    }
    if (pairs == 0) continue;
    spfh.col(ii) = h * (100.0f / static_cast<float>(pairs));
    spfh_valid[i] = 1;
  }

  FpfhFeatures out;
  out.descriptors = Eigen::MatrixXf::Zero(kFpfhDims, static_cast<Eigen::Index>(n));
  out.valid.assign(n, 0);
  // The smallest distance used as a weight denominator: a (near-)duplicate point must not take all the weight.
  const float min_distance = 1e-3f * options.radius_m;

#pragma omp parallel for num_threads(options.num_threads) schedule(dynamic, 32) if (parallel)
  for (int ii = 0; ii < count; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (!spfh_valid[i]) continue;
    Histogram neighborhood = Histogram::Zero();
    float weight_sum = 0;
    for (const Neighbor& nb : neighbors[i]) {
      if (!spfh_valid[nb.index]) continue;
      const float w = 1.0f / std::max(std::sqrt(nb.distance_sq), min_distance);
      neighborhood += w * spfh.col(static_cast<Eigen::Index>(nb.index));
      weight_sum += w;
    }
    Histogram h = spfh.col(ii);
    if (weight_sum > 0) h += neighborhood / weight_sum;
    normalise_blocks(h);
    out.descriptors.col(ii) = h;
    out.valid[i] = 1;
  }
  return out;
}

}  // namespace recal
