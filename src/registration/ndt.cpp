#include "recal/registration/engine/ndt.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "normal_equations.hpp"
#include "pair_passes.hpp"
#include "recal/core/error.hpp"
#include "recal/registration/engine/line_search.hpp"
#include "tangent_solve.hpp"

namespace recal {

NdtScoreConstants ndt_score_constants(double outlier_ratio, double resolution_m) {
  if (!(outlier_ratio > 0 && outlier_ratio < 1) || !(resolution_m > 0)) {
    throw Error("NDT: the outlier ratio must be in (0, 1) and the resolution positive", ErrorKind::kUsage);
  }
  // Magnusson 2009, eqs. (6.7)-(6.9): Gaussian + uniform mixture, its negative log fitted by a Gaussian.
  const double c1 = 10.0 * (1.0 - outlier_ratio);
  const double c2 = outlier_ratio / (resolution_m * resolution_m * resolution_m);
  const double d3 = -std::log(c2);
  NdtScoreConstants k;
  k.d1 = -std::log(c1 + c2) - d3;
  k.d2 = -2.0 * std::log((-std::log(c1 * std::exp(-0.5) + c2) - d3) / k.d1);
  return k;
}

namespace {

// Relative rounding of a score summed in double over up to millions of points, with margin.
constexpr double kScoreResolution = 1e-12;

// The sums over the Gaussians near one transformed point p, in 3D, from which its score, gradient and Hessian follow
// (eqs. (6.12)-(6.13)): with s = -d1 d2 exp(-d2 q^T A q / 2) per Gaussian,
//   f = sum d1 exp(-d2 q^T A q / 2),   v = sum s A q,   M = sum s (A - d2 (A q)(A q)^T),
// the point's gradient is J^T v and its Hessian J^T M J + sum s q^T A d2p/dxi2, with J = dp/dxi = [-[p]x, I].
struct PointTerms {
  double f = 0;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
};

template <bool kHessian>
void add_gaussian(const Eigen::Vector3d& p, const Eigen::Vector3d& mu, const Eigen::Matrix3d& A,
                  const NdtScoreConstants& k, PointTerms& t) {
  const Eigen::Vector3d q = p - mu;
  const Eigen::Vector3d Aq = A * q;
  const double e = std::exp(-0.5 * k.d2 * q.dot(Aq));
  t.f += k.d1 * e;
  const double s = -k.d1 * k.d2 * e;
  t.v += s * Aq;
  if constexpr (kHessian) t.M.noalias() += s * (A - k.d2 * Aq * Aq.transpose());
}

// The terms of p against every Gaussian near it.
template <bool kHessian>
PointTerms point_terms(const NdtVoxelMap& map, bool neighbours, const NdtScoreConstants& k, const Eigen::Vector3d& p) {
  NdtVoxelMap::NearCells cells;
  const std::size_t count = map.near(p, neighbours, cells);
  PointTerms t;
  for (std::size_t n = 0; n < count; ++n) {
    add_gaussian<kHessian>(p, map.mean(cells[n]), map.information(cells[n]), k, t);
  }
  return t;
}

// The second-order term of eq. (6.13), sum s q^T A d2p/dxi_a dxi_b = v^T d2p/dxi_a dxi_b, for p(xi) = exp(xi) p:
//   d2p/dw_a dw_b = (e_a x (e_b x p) + e_b x (e_a x p)) / 2  ->  (p v^T + v p^T) / 2 - (v . p) I
//   d2p/dw_a dv_b = e_a x e_b / 2 (from V(w) v = v + w x v / 2 + ...)  ->  -[v]x / 2
//   d2p/dv_a dv_b = 0.
Eigen::Matrix3d second_order_rotation(const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  return 0.5 * (p * v.transpose() + v * p.transpose()) - v.dot(p) * Eigen::Matrix3d::Identity();
}
Eigen::Matrix3d second_order_mixed(const Eigen::Vector3d& v) { return -0.5 * skew(v); }

// A point's score, gradient and Hessian, weighted by w, into the normal-equation sums.
void add_point_terms(double* sums, const Eigen::Vector3d& p, const PointTerms& t, double w) {
  detail::add_point_information(sums, p, w * t.M);
  const Eigen::Vector3d wv = w * t.v;
  detail::add_rotation_rows(sums, second_order_rotation(p, wv), second_order_mixed(wv));
  detail::add_point_gradient(sums, p, wv);
  sums[27] += w * t.f;
  sums[28] += 1;
  sums[29] += 1;
}

}  // namespace

void ndt_point_score(const Eigen::Isometry3d& T, const Eigen::Vector3d& x, const Eigen::Vector3d& mu,
                     const Eigen::Matrix3d& A, const NdtScoreConstants& constants, double& f, Vector6d& g,
                     Matrix6d& H) {
  const Eigen::Vector3d p = T * x;
  PointTerms t;
  add_gaussian<true>(p, mu, A, constants, t);
  double sums[detail::kSystemWidth] = {};
  add_point_terms(sums, p, t, 1.0);
  LinearSystem system;
  detail::to_linear_system(sums, system);
  f = system.cost;
  g = system.b;
  H = system.H;
}

// ---- voxel map ---------------------------------------------------------------------------------------------------

std::uint64_t NdtVoxelMap::key(std::int64_t i, std::int64_t j, std::int64_t k) {
  // 21 bits per axis around an offset: +-1e6 cells, far beyond any work cell at any useful resolution.
  constexpr std::int64_t kOffset = 1 << 20;
  constexpr std::uint64_t kMask = (1u << 21) - 1;
  return (static_cast<std::uint64_t>(i + kOffset) & kMask) | ((static_cast<std::uint64_t>(j + kOffset) & kMask) << 21) |
         ((static_cast<std::uint64_t>(k + kOffset) & kMask) << 42);
}

namespace {

constexpr std::uint64_t kEmptySlot = std::numeric_limits<std::uint64_t>::max();

std::uint64_t slot_hash(std::uint64_t key) { return (key * 0x9E3779B97F4A7C15ull) >> 17; }

}  // namespace

NdtVoxelMap::NdtVoxelMap(const RegistrationCloud& target, const NdtOptions& options)
    : resolution_(options.resolution_m) {
  if (!(resolution_ > 0)) throw Error("NDT: the resolution must be positive", ErrorKind::kUsage);
  if (options.min_points_per_voxel < 3) throw Error("NDT: at least 3 points per voxel", ErrorKind::kUsage);
  if (!(options.min_eigenvalue_ratio > 0 && options.min_eigenvalue_ratio <= 1)) {
    throw Error("NDT: min_eigenvalue_ratio must be in (0, 1]", ErrorKind::kUsage);
  }
  // Sort the points by cell so that each cell's points are contiguous and the map is built in a fixed order.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(target.count_usable());
  for (std::size_t i = 0; i < target.size(); ++i) {
    if (!target.usable(i)) continue;
    const Eigen::Vector3d p = target.point(i) / resolution_;
    keyed.emplace_back(key(static_cast<std::int64_t>(std::floor(p.x())), static_cast<std::int64_t>(std::floor(p.y())),
                           static_cast<std::int64_t>(std::floor(p.z()))),
                       static_cast<std::uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint64_t> cell_keys;
  for (std::size_t begin = 0; begin < keyed.size();) {
    std::size_t end = begin;
    while (end < keyed.size() && keyed[end].first == keyed[begin].first) ++end;
    const std::size_t m = end - begin;
    if (m >= static_cast<std::size_t>(options.min_points_per_voxel)) {
      // Magnusson 2009, eqs. (6.1)-(6.2) (the study's eq. (15)): mean and sample covariance of the cell.
      Eigen::Vector3d mu = Eigen::Vector3d::Zero();
      for (std::size_t k = begin; k < end; ++k) mu += target.point(keyed[k].second);
      mu /= static_cast<double>(m);
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      for (std::size_t k = begin; k < end; ++k) {
        const Eigen::Vector3d d = target.point(keyed[k].second) - mu;
        S += d * d.transpose();
      }
      S /= static_cast<double>(m - 1);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(S);
      Eigen::Vector3d lambda = solver.eigenvalues();
      if (solver.info() == Eigen::Success && lambda(2) > 0) {
        // Flat or linear cells: raise small eigenvalues so S stays invertible (Magnusson 2009, sec. 6.2).
        lambda = lambda.cwiseMax(options.min_eigenvalue_ratio * lambda(2));
        const Eigen::Matrix3d& V = solver.eigenvectors();
        mean_.push_back(mu);
        information_.push_back(V * lambda.cwiseInverse().asDiagonal() * V.transpose());
        normal_.push_back(V.col(0));
        cell_keys.push_back(keyed[begin].first);
      }
    }
    begin = end;
  }
  std::size_t slots = 16;
  while (slots < 2 * cell_keys.size()) slots *= 2;
  slot_key_.assign(slots, kEmptySlot);
  slot_value_.assign(slots, kNoMatch);
  slot_mask_ = slots - 1;
  for (std::size_t c = 0; c < cell_keys.size(); ++c) {
    std::uint64_t s = slot_hash(cell_keys[c]) & slot_mask_;
    while (slot_key_[s] != kEmptySlot) s = (s + 1) & slot_mask_;
    slot_key_[s] = cell_keys[c];
    slot_value_[s] = static_cast<std::uint32_t>(c);
  }
}

std::uint32_t NdtVoxelMap::lookup_cell(std::int64_t i, std::int64_t j, std::int64_t k) const {
  const std::uint64_t cell = key(i, j, k);
  for (std::uint64_t s = slot_hash(cell) & slot_mask_;; s = (s + 1) & slot_mask_) {
    if (slot_key_[s] == cell) return slot_value_[s];
    if (slot_key_[s] == kEmptySlot) return kNoMatch;
  }
}

std::uint32_t NdtVoxelMap::lookup(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d c = p / resolution_;
  if (!c.allFinite() || c.cwiseAbs().maxCoeff() > 1e6) return kNoMatch;
  return lookup_cell(static_cast<std::int64_t>(std::floor(c.x())), static_cast<std::int64_t>(std::floor(c.y())),
                     static_cast<std::int64_t>(std::floor(c.z())));
}

std::size_t NdtVoxelMap::near(const Eigen::Vector3d& p, bool neighbours, NearCells& out) const {
  const Eigen::Vector3d c = p / resolution_;
  if (!c.allFinite() || c.cwiseAbs().maxCoeff() > 1e6) return 0;
  const std::int64_t i = static_cast<std::int64_t>(std::floor(c.x()));
  const std::int64_t j = static_cast<std::int64_t>(std::floor(c.y()));
  const std::int64_t k = static_cast<std::int64_t>(std::floor(c.z()));
  if (!neighbours) {
    const std::uint32_t cell = lookup_cell(i, j, k);
    if (cell == kNoMatch) return 0;
    out[0] = cell;
    return 1;
  }
  const double radius_sq = resolution_ * resolution_;
  std::size_t count = 0;
  for (std::int64_t di = -1; di <= 1; ++di) {
    for (std::int64_t dj = -1; dj <= 1; ++dj) {
      for (std::int64_t dk = -1; dk <= 1; ++dk) {
        const std::uint32_t cell = lookup_cell(i + di, j + dj, k + dk);
        if (cell != kNoMatch && (p - mean_[cell]).squaredNorm() <= radius_sq) out[count++] = cell;
      }
    }
  }
  return count;
}

std::uint32_t NdtVoxelMap::find(const Eigen::Vector3d& p, bool neighbours) const {
  NearCells cells;
  const std::size_t count = near(p, neighbours, cells);
  std::uint32_t best = kNoMatch;
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t n = 0; n < count; ++n) {
    const Eigen::Vector3d q = p - mean_[cells[n]];
    const double distance = q.dot(information_[cells[n]] * q);
    if (distance < best_distance) {
      best_distance = distance;
      best = cells[n];
    }
  }
  return best;
}

// ---- associator --------------------------------------------------------------------------------------------------

NdtAssociator::NdtAssociator(const RegistrationProblem& problem, const NdtVoxelMap& map, bool search_neighbours)
    : problem_(problem), map_(map), search_neighbours_(search_neighbours) {}

void NdtAssociator::associate(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& out) const {
  const RegistrationCloud& source = problem_.source();
  out.resize(source.size());
  detail::for_each_block(source.size(), num_threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d p = T_centred * source.point(i);
      const std::uint32_t k = map_.find(p, search_neighbours_);
      out.target[i] = k;
      out.distance_sq[i] = k == kNoMatch ? 0.0f : static_cast<float>((p - map_.mean(k)).squaredNorm());
    }
  });
}

// ---- model -------------------------------------------------------------------------------------------------------

NdtModel::NdtModel(const NdtVoxelMap& map, const NdtOptions& options)
    : map_(map), options_(options), constants_(ndt_score_constants(options.outlier_ratio, options.resolution_m)) {
  if (!(options.step_size_m > 0)) throw Error("NDT: the step size must be positive", ErrorKind::kUsage);
  line_search_.sufficient_decrease = options.line_search_sufficient_decrease;
  line_search_.curvature = options.line_search_curvature;
  line_search_.max_evaluations = options.max_line_search_evaluations;
  line_search_.step_max = options.step_size_m;
  line_search_.validate();
}

void NdtModel::residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                              const Correspondences& pairs, int num_threads, std::vector<double>& sizes) const {
  const RegistrationCloud& source = problem.source();
  detail::pair_sizes(pairs, num_threads, sizes, [&](std::size_t i, std::uint32_t k) {
    const Eigen::Vector3d q = T_centred * source.point(i) - map_.mean(k);
    return std::sqrt(std::max(0.0, q.dot(map_.information(k) * q)));
  });
}

void NdtModel::linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                         const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
                         LinearSystem& system) const {
  const RegistrationCloud& source = problem.source();
  detail::accumulate_pairs(pairs, weights, num_threads, partial_sums_, system,
                           [&](std::size_t i, std::uint32_t, double w, double* sums) {
                             const Eigen::Vector3d p = T_centred * source.point(i);
                             const PointTerms t = point_terms<true>(map_, options_.search_neighbours, constants_, p);
                             add_point_terms(sums, p, t, w);
                           });
}

void NdtModel::score(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                     const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
                     double& value, Vector6d& gradient) const {
  const RegistrationCloud& source = problem.source();
  double total[7];
  detail::reduce_blocks(pairs.size(), num_threads, 7, partial_sums_, total,
                        [&](std::size_t begin, std::size_t end, double* sums) {
                          for (std::size_t i = begin; i < end; ++i) {
                            if (!pairs.matched(i)) continue;
                            const double w = weights.empty() ? 1.0 : weights[i];
                            if (!(w > 0)) continue;
                            const Eigen::Vector3d p = T_centred * source.point(i);
                            const PointTerms t = point_terms<false>(map_, options_.search_neighbours, constants_, p);
                            const Eigen::Vector3d wv = w * t.v;
                            const Eigen::Vector3d pv = p.cross(wv);
                            for (int a = 0; a < 3; ++a) {
                              sums[a] += pv(a);
                              sums[3 + a] += wv(a);
                            }
                            sums[6] += w * t.f;
                          }
                        });
  gradient = Eigen::Map<const Vector6d>(total);
  value = total[6];
}

bool NdtModel::update(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                      const LinearSystem& system, const Correspondences& pairs, const std::vector<double>& weights,
                      int num_threads, Eigen::Isometry3d& T_next) const {
  if (!system.H.allFinite() || !system.b.allFinite()) return false;
  T_next = T_centred;
  // Newton's direction H dxi = -g, solved in the normalised space (rotation as displacement at the length scale L)
  // with the Hessian as it is; eigenvalues smaller in magnitude than 1e-6 of the largest are raised to that, sign
  // kept. Where H is indefinite the direction may climb: it is then reversed.
  const Vector6d s = detail::tangent_scale(problem.length_scale_m());
  const Matrix6d Hn = s.asDiagonal() * system.H * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(0.5 * (Hn + Hn.transpose()));
  if (solver.info() != Eigen::Success) return false;
  Vector6d lambda = solver.eigenvalues();
  const double largest = lambda.cwiseAbs().maxCoeff();
  if (!(largest > 0)) return true;
  for (int k = 0; k < 6; ++k) {
    if (std::abs(lambda(k)) < 1e-6 * largest) lambda(k) = std::copysign(1e-6 * largest, lambda(k));
  }
  const Matrix6d& V = solver.eigenvectors();
  const Vector6d bn = s.asDiagonal() * system.b;
  Vector6d newton_n = -(V * lambda.cwiseInverse().asDiagonal() * V.transpose()) * bn;
  if (newton_n.dot(bn) > 0) newton_n = -newton_n;
  const double newton_length_m = newton_n.norm();
  if (!(newton_length_m > 0)) return true;
  // The unit direction: xi = alpha u moves the data by alpha [m] (normalised length).
  const Vector6d u = s.asDiagonal() * (newton_n / newton_length_m);
  const double slope0 = system.b.dot(u);
  // Where the decrease the Newton step promises, -slope0 x length / 2, is below the score's rounding, no line
  // search can tell the trial values apart (it would spend its evaluations on noise): the Newton step is taken.
  if (-0.5 * slope0 * newton_length_m <= kScoreResolution * std::abs(system.cost)) {
    T_next = se3_exp(newton_length_m * u) * T_centred;
    return true;
  }
  const LineSearchFunction phi = [&](double alpha, double& value, double& slope) {
    Vector6d gradient;
    score(problem, se3_exp(alpha * u) * T_centred, pairs, weights, num_threads, value, gradient);
    slope = gradient.dot(u);  // exp((alpha + h) u) = exp(h u) exp(alpha u): the left gradient at the trial pose
  };
  const LineSearchResult searched = more_thuente_line_search(phi, system.cost, slope0,
                                                             std::min(newton_length_m, options_.step_size_m),
                                                             line_search_);
  if (searched.step > 0 && searched.value < system.cost) T_next = se3_exp(searched.step * u) * T_centred;
  return true;
}

Matrix6d NdtModel::covariance(const LinearSystem& system, double length_scale_m) const {
  return detail::pseudo_inverse(system.H, length_scale_m);
}

// ---- cell planes -------------------------------------------------------------------------------------------------

void NdtCellPlaneModel::residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                       const Correspondences& pairs, int num_threads,
                                       std::vector<double>& sizes) const {
  const RegistrationCloud& source = problem.source();
  detail::pair_sizes(pairs, num_threads, sizes, [&](std::size_t i, std::uint32_t k) {
    return std::abs(map_.normal(k).dot(T_centred * source.point(i) - map_.mean(k)));
  });
}

void NdtCellPlaneModel::linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                  const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
                                  LinearSystem& system) const {
  const RegistrationCloud& source = problem.source();
  detail::accumulate_pairs(pairs, weights, num_threads, partial_sums_, system,
                           [&](std::size_t i, std::uint32_t k, double w, double* sums) {
                             const Eigen::Vector3d p = T_centred * source.point(i);
                             const Eigen::Vector3d& n = map_.normal(k);
                             const Eigen::Vector3d pn = p.cross(n);
                             const double J[6] = {pn.x(), pn.y(), pn.z(), n.x(), n.y(), n.z()};
                             detail::add_scalar_residual(sums, J, n.dot(p - map_.mean(k)), w);
                           });
}

}  // namespace recal
