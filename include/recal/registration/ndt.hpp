#pragma once
// 3D-NDT, point-to-distribution (Biber & Strasser 2003; Magnusson 2009, ch. 6): the target becomes a grid of voxel
// Gaussians (mean, covariance of the points in each cell, eqs. (6.1)-(6.2) / the study's eq. (15)); each transformed
// source point is scored against the Gaussian of the cell it falls in, and Newton's method with a line search
// maximises the score. The associator is the voxel lookup.
//
// Outliers (Magnusson 2009, sec. 6.1.1, eqs. (6.7)-(6.9)): the point density is a mixture of the cell's Gaussian and
// a uniform density, p(x) = c1 exp(-x^T S^-1 x / 2) + c2, with c2 = p_o / r^3 (outlier ratio p_o spread over a cell
// of edge r) and c1 = 10 (1 - p_o) (the inlier normalisation; Magnusson fixes it per map rather than per cell).
// Its negative log -log(p(x)) is approximated by d1 exp(-d2 x^T S^-1 x / 2) + d3, fitted at x = 0, at one standard
// deviation and at infinity:
//   d3 = -log(c2),  d1 = -log(c1 + c2) - d3,  d2 = -2 log((-log(c1 exp(-1/2) + c2) - d3) / d1).
// The loop minimises sum_k d1 exp(-d2 q_k^T S_k^-1 q_k / 2) (d1 < 0) with q_k = T x_k - mu_k, using the exact
// gradient and Hessian of that score (Magnusson eqs. (6.12)-(6.13), here for the perturbation T <- exp(xi) T).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "recal/registration/associator.hpp"
#include "recal/registration/residual_model.hpp"

namespace recal {

struct NdtOptions {
  double resolution_m = 0.1;        ///< voxel edge r [m]; the method's main scale parameter
  double outlier_ratio = 0.55;      ///< p_o in (0, 1): expected fraction of source points with no surface nearby
  double step_size_m = 0.1;         ///< longest Newton step (translation + length x rotation) [m]
  int min_points_per_voxel = 5;     ///< cells with fewer points get no Gaussian (Magnusson: at least 5)
  /// Covariance conditioning: eigenvalues below this fraction of the largest are raised to it, so flat cells stay
  /// invertible (Magnusson 2009, sec. 6.2).
  double min_eigenvalue_ratio = 0.01;
  int max_line_search_steps = 10;   ///< backtracking halvings of the Newton step
  /// Score each point against the closest (Mahalanobis) Gaussian among its own and the 26 adjacent cells instead of
  /// its own cell only. Points near a cell border then see the surface on the other side, which widens the basin of
  /// convergence much as Magnusson's overlapping grids do (2009, sec. 6.3.2), at 27 lookups per point.
  bool search_neighbours = true;
  /// Default divergence guard (register_clouds): when the convergence criteria set no bound of their own
  /// (max_translation_from_initial_m and max_rotation_from_initial_deg both unset), a level stops as `diverged` once
  /// its estimate rotated more than divergence_rotation_deg away from the level's initial guess or moved the source
  /// centroid farther from it than divergence_extent_fraction x the source's extent (the diagonal of its bounding
  /// box). NDT has no correspondence gate: on sparse clouds, whose cells hold few points, the score can keep rising
  /// while the estimate turns away from the surface (the 397-point bunny, 15 degrees from the truth, ends 38-56
  /// degrees from its guess with 3 and 8 cm cells), and such a pose is no refinement of the guess. Unset: no bound.
  std::optional<double> divergence_rotation_deg = 30.0;
  std::optional<double> divergence_extent_fraction = 0.5;
};

/// The d1, d2 constants above for an outlier ratio and a resolution (d3 does not affect the optimum).
struct NdtScoreConstants {
  double d1 = 0;
  double d2 = 0;
};
NdtScoreConstants ndt_score_constants(double outlier_ratio, double resolution_m);

/// Score of one point and its derivatives with respect to xi (T <- exp(xi) T) at xi = 0:
/// f = d1 exp(-d2 q^T A q / 2), q = T x - mu, A = S^-1; g = df/dxi, H = d2f/dxi2 (including the second derivative of
/// the transformed point, Magnusson eq. (6.13)).
void ndt_point_score(const Eigen::Isometry3d& T, const Eigen::Vector3d& x, const Eigen::Vector3d& mu,
                     const Eigen::Matrix3d& A, const NdtScoreConstants& constants, double& f, Vector6d& g,
                     Matrix6d& H);

/// The voxel Gaussians of a target (centred coordinates of the problem's target). Immutable after construction.
class NdtVoxelMap {
 public:
  NdtVoxelMap(const RegistrationCloud& target, const NdtOptions& options);

  std::size_t size() const { return mean_.size(); }
  double resolution_m() const { return resolution_; }
  /// The Gaussian whose cell contains p (centred target coordinates), or kNoMatch.
  std::uint32_t lookup(const Eigen::Vector3d& p) const;
  /// The Gaussian with the smallest Mahalanobis distance to p among p's cell and its 26 neighbours, or kNoMatch.
  std::uint32_t lookup_closest(const Eigen::Vector3d& p) const;
  /// lookup_closest when `neighbours`, else lookup.
  std::uint32_t find(const Eigen::Vector3d& p, bool neighbours) const {
    return neighbours ? lookup_closest(p) : lookup(p);
  }
  const Eigen::Vector3d& mean(std::uint32_t k) const { return mean_[k]; }
  const Eigen::Matrix3d& information(std::uint32_t k) const { return information_[k]; }  ///< S^-1

 private:
  static std::uint64_t key(std::int64_t i, std::int64_t j, std::int64_t k);
  std::uint32_t lookup_cell(std::int64_t i, std::int64_t j, std::int64_t k) const;
  double resolution_;
  std::vector<Eigen::Vector3d> mean_;
  std::vector<Eigen::Matrix3d> information_;
  // Open-addressing hash of cell keys -> Gaussian index (power-of-two table, linear probing).
  std::vector<std::uint64_t> slot_key_;
  std::vector<std::uint32_t> slot_value_;
  std::uint64_t slot_mask_ = 0;
};

/// The NDT association: each transformed source point -> the Gaussian of its cell.
class NdtAssociator final : public Associator {
 public:
  /// Keeps references to both; they must outlive the associator.
  NdtAssociator(const RegistrationProblem& problem, const NdtVoxelMap& map, bool search_neighbours = true);
  std::string name() const override { return "ndt_voxels"; }
  void associate(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& out) const override;

 private:
  const RegistrationProblem& problem_;
  const NdtVoxelMap& map_;
  bool search_neighbours_;
};

/// The NDT score as a residual model. Robust kernel weights, when given, scale each point's score.
class NdtModel final : public ResidualModel {
 public:
  NdtModel(const NdtVoxelMap& map, const NdtOptions& options);
  std::string name() const override { return "ndt"; }
  ProblemAttributes attributes() const override { return {}; }
  void residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                      const Correspondences& pairs, int num_threads, std::vector<double>& sizes) const override;
  /// H and b of the score (cost = score, negative; lower is better).
  void linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const Correspondences& pairs,
                 const std::vector<double>& weights, int num_threads, LinearSystem& system) const override;
  /// Newton step (Hessian made positive definite where it is not), clamped to step_size_m, then backtracking
  /// until the score (re-associated at the trial pose) decreases.
  bool update(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const LinearSystem& system,
              const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
              Eigen::Isometry3d& T_next) const override;
  /// The inverse of the score Hessian (Laplace approximation of the NDT likelihood), positive part only.
  Matrix6d covariance(const LinearSystem& system, double length_scale_m) const override;

  /// Total score at T, every source point looked up afresh (the line search's objective).
  double score(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
               const std::vector<double>& weights, int num_threads) const;

 private:
  const NdtVoxelMap& map_;
  NdtOptions options_;
  NdtScoreConstants constants_;
  mutable std::vector<double> partial_sums_;
};

}  // namespace recal
