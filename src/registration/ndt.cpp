#include "recal/registration/ndt.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "pair_passes.hpp"
#include "recal/core/error.hpp"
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

void ndt_point_score(const Eigen::Isometry3d& T, const Eigen::Vector3d& x, const Eigen::Vector3d& mu,
                     const Eigen::Matrix3d& A, const NdtScoreConstants& constants, double& f, Vector6d& g,
                     Matrix6d& H) {
  const Eigen::Vector3d p = T * x;
  const Eigen::Vector3d q = p - mu;
  const Eigen::Vector3d Aq = A * q;
  const double e = std::exp(-0.5 * constants.d2 * q.dot(Aq));
  f = constants.d1 * e;
  // First derivatives of p(xi) = exp(xi) p at 0: columns of J = [-[p]x, I].
  Eigen::Matrix<double, 3, 6> J;
  J.leftCols<3>() = -skew(p);
  J.rightCols<3>().setIdentity();
  const Vector6d qAJ = J.transpose() * Aq;  // q^T A dp/dxi_i
  const double scale = -constants.d1 * constants.d2 * e;
  g = scale * qAJ;  // Magnusson 2009, eq. (6.12)
  // Eq. (6.13): -d1 d2 e [-d2 (q^T A J_i)(q^T A J_j) + J_j^T A J_i + q^T A d2p/dxi_i dxi_j].
  Matrix6d second = Matrix6d::Zero();
  // d2p/dw_a dw_b = (e_a x (e_b x p) + e_b x (e_a x p)) / 2, so q^T A of it = (Aq)^T of it.
  for (int a = 0; a < 3; ++a) {
    for (int b = a; b < 3; ++b) {
      const Eigen::Vector3d ea = Eigen::Vector3d::Unit(a), eb = Eigen::Vector3d::Unit(b);
      const Eigen::Vector3d d2p = 0.5 * (ea.cross(eb.cross(p)) + eb.cross(ea.cross(p)));
      second(a, b) = second(b, a) = Aq.dot(d2p);
    }
  }
  // d2p/dw_a dv_b = (e_a x e_b) / 2 (from V(w) v = v + w x v / 2 + ...).
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      const Eigen::Vector3d d2p = 0.5 * Eigen::Vector3d::Unit(a).cross(Eigen::Vector3d::Unit(b));
      second(a, 3 + b) = second(3 + b, a) = Aq.dot(d2p);
    }
  }
  H = scale * (-constants.d2 * qAJ * qAJ.transpose() + J.transpose() * A * J + second);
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

std::uint32_t NdtVoxelMap::lookup_closest(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d c = p / resolution_;
  if (!c.allFinite() || c.cwiseAbs().maxCoeff() > 1e6) return kNoMatch;
  const std::int64_t i = static_cast<std::int64_t>(std::floor(c.x()));
  const std::int64_t j = static_cast<std::int64_t>(std::floor(c.y()));
  const std::int64_t k = static_cast<std::int64_t>(std::floor(c.z()));
  std::uint32_t best = kNoMatch;
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::int64_t di = -1; di <= 1; ++di) {
    for (std::int64_t dj = -1; dj <= 1; ++dj) {
      for (std::int64_t dk = -1; dk <= 1; ++dk) {
        const std::uint32_t cell = lookup_cell(i + di, j + dj, k + dk);
        if (cell == kNoMatch) continue;
        const Eigen::Vector3d q = p - mean_[cell];
        const double distance = q.dot(information_[cell] * q);
        if (distance < best_distance) {  // fixed visiting order: ties go to the first cell
          best_distance = distance;
          best = cell;
        }
      }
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
                           [&](std::size_t i, std::uint32_t k, double w, double* sums) {
                             double f;
                             Vector6d g;
                             Matrix6d H;
                             ndt_point_score(T_centred, source.point(i), map_.mean(k), map_.information(k),
                                             constants_, f, g, H);
                             int idx = 0;
                             for (int a = 0; a < 6; ++a) {
                               for (int c = a; c < 6; ++c) sums[idx++] += w * H(a, c);
                               sums[21 + a] += w * g(a);
                             }
                             sums[27] += w * f;
                             sums[28] += 1;
                             sums[29] += 1;
                           });
}

double NdtModel::score(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                       const std::vector<double>& weights, int num_threads) const {
  const RegistrationCloud& source = problem.source();
  double total = 0;
  detail::reduce_blocks(source.size(), num_threads, 1, partial_sums_, &total,
                        [&](std::size_t begin, std::size_t end, double* sums) {
                          for (std::size_t i = begin; i < end; ++i) {
                            const double w = weights.empty() ? 1.0 : weights[i];
                            if (!(w > 0)) continue;
                            const Eigen::Vector3d p = T_centred * source.point(i);
                            const std::uint32_t k = map_.find(p, options_.search_neighbours);
                            if (k == kNoMatch) continue;
                            const Eigen::Vector3d q = p - map_.mean(k);
                            sums[0] += w * constants_.d1 * std::exp(-0.5 * constants_.d2 * q.dot(map_.information(k) * q));
                          }
                        });
  return total;
}

bool NdtModel::update(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                      const LinearSystem& system, const Correspondences&, const std::vector<double>& weights,
                      int num_threads, Eigen::Isometry3d& T_next) const {
  if (!system.H.allFinite() || !system.b.allFinite()) return false;
  const double L = problem.length_scale_m();
  // Newton direction with the Hessian made positive definite: in the normalised space each eigenvalue is replaced
  // by its magnitude (floored), so the step always descends.
  const Vector6d s = detail::tangent_scale(L);
  const Matrix6d Hn = s.asDiagonal() * system.H * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(0.5 * (Hn + Hn.transpose()));
  if (solver.info() != Eigen::Success) return false;
  Vector6d lambda = solver.eigenvalues().cwiseAbs();
  const double largest = lambda.maxCoeff();
  if (!(largest > 0)) {
    T_next = T_centred;
    return true;
  }
  lambda = lambda.cwiseMax(1e-6 * largest);
  const Matrix6d& V = solver.eigenvectors();
  const Vector6d bn = s.asDiagonal() * system.b;
  Vector6d yn = -(V * lambda.cwiseInverse().asDiagonal() * V.transpose()) * bn;
  // Step length in metres: translation plus rotation as displacement at the data's scale.
  const double length = yn.norm();
  if (length > options_.step_size_m) yn *= options_.step_size_m / length;
  const Vector6d xi = s.asDiagonal() * yn;
  const double slope = system.b.dot(xi);  // < 0 for a descent direction
  // Backtracking (Armijo) on the score, re-looked-up at each trial pose. The baseline is recomputed the same way
  // (rejectors may have removed pairs from system.cost).
  const double current = score(problem, T_centred, weights, num_threads);
  double alpha = 1.0;
  for (int k = 0; k <= options_.max_line_search_steps; ++k, alpha *= 0.5) {
    const Eigen::Isometry3d trial = se3_exp(alpha * xi) * T_centred;
    if (score(problem, trial, weights, num_threads) <= current + 1e-4 * alpha * slope) {
      T_next = trial;
      return true;
    }
  }
  T_next = T_centred;  // no decrease along the Newton direction: at a (local) minimum of the score
  return true;
}

Matrix6d NdtModel::covariance(const LinearSystem& system, double length_scale_m) const {
  return detail::pseudo_inverse(system.H, length_scale_m);
}

}  // namespace recal
