#pragma once
// 3D-NDT, point-to-distribution (Biber & Strasser 2003; Magnusson 2009, "The three-dimensional normal-distributions
// transform", ch. 6): the target becomes a grid of voxel Gaussians, and the pose that maximises the likelihood of
// the transformed source points under them is found by Newton's method with a More-Thuente line search.
//
// Cells: a voxel grid of edge r; a cell with at least min_points_per_voxel points gets the mean and sample covariance
// of its points (eqs. (6.1)-(6.2), the study's eq. (15)); eigenvalues below min_eigenvalue_ratio of the largest are
// raised to it, so flat and linear cells stay invertible.
//
// Score (sec. 6.1.1, eqs. (6.7)-(6.9)): the point density near a cell is a mixture of its Gaussian and a uniform
// outlier density, p(x) = c1 exp(-x^T S^-1 x / 2) + c2, with c2 = p_o / r^3 (outlier ratio p_o over a cell) and
// c1 = 10 (1 - p_o). Its negative log is approximated by d1 exp(-d2 x^T S^-1 x / 2) + d3, fitted at x = 0, at one
// standard deviation and at infinity:
//   d3 = -log(c2),  d1 = -log(c1 + c2) - d3,  d2 = -2 log((-log(c1 exp(-1/2) + c2) - d3) / d1).
// The loop minimises the score (eq. (6.10) without the constant d3; d1 < 0, so lower is better)
//   f(T) = sum_k sum_{cells c near T x_k} d1 exp(-d2 q^T S_c^-1 q / 2),   q = T x_k - mu_c,
// with its exact gradient and Hessian (eqs. (6.12)-(6.13)); the derivatives of the transformed point, first and
// second order, are those of the perturbation T <- exp(xi) T (xi = [w; v], rotation [rad], translation [m]) where
// Magnusson differentiates Euler angles. The cells near a point are, by default, every cell of the 3 x 3 x 3 block
// around it whose mean lies within one cell edge of it, so that the score of a point changes smoothly as it crosses
// a cell border (single-cell scoring leaves steps in the score there); `search_neighbours = false` scores a point
// against its own cell only, as the basic algorithm does.
//
// Step: Newton's direction -H^-1 g (solved in the scale-normalised tangent space, eigenvalues of H kept with their
// sign and floored in magnitude at 1e-6 of the largest), reversed where an indefinite H makes it climb, then a
// More-Thuente line search (line_search.hpp) along exp(alpha u) T with u that direction scaled to unit displacement
// [m]: alpha starts at the Newton step's length and never exceeds step_size_m. exp(alpha u) is a one-parameter
// subgroup, so the line search's slope at alpha is the exact gradient there projected on u. The line search scores
// the points that the iteration's association matched, each against the cells near it at the trial pose.
//
// Thread-safety: NdtVoxelMap is immutable after construction; NdtAssociator, NdtModel and NdtCellPlaneModel are
// pieces of one registration (residual_model.hpp): their const methods reuse scratch memory. Results are bitwise
// identical for any num_threads.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "recal/registration/engine/associator.hpp"
#include "recal/registration/engine/line_search.hpp"
#include "recal/registration/engine/residual_model.hpp"

namespace recal {

struct NdtOptions {
  double resolution_m = 0.1;        ///< voxel edge r [m]; the method's main scale parameter
  double outlier_ratio = 0.55;      ///< p_o in (0, 1): expected fraction of source points with no surface nearby
  /// Longest step of the line search [m]: |(L w, v)|, translation plus rotation as displacement at the source's RMS
  /// radius L.
  double step_size_m = 0.02;
  int min_points_per_voxel = 5;     ///< cells with fewer points get no Gaussian (Magnusson: at least 5)
  /// Covariance conditioning: eigenvalues below this fraction of the largest are raised to it, so flat cells stay
  /// invertible.
  double min_eigenvalue_ratio = 0.01;
  double line_search_sufficient_decrease = 1e-4;  ///< More-Thuente mu
  double line_search_curvature = 0.9;             ///< More-Thuente eta
  int max_line_search_evaluations = 10;           ///< score evaluations per line search
  /// Score each point against every cell near it (the 3 x 3 x 3 block around it, means within one cell edge)
  /// instead of its own cell only.
  bool search_neighbours = true;
  /// Default divergence guard (register_clouds): when the convergence criteria set no bound of their own
  /// (max_translation_from_initial_m and max_rotation_from_initial_deg both unset), a level stops as `diverged` once
  /// its estimate rotated more than divergence_rotation_deg away from the level's initial guess or moved the source
  /// centroid farther from it than divergence_extent_fraction x the source's extent (the diagonal of its bounding
  /// box). NDT has no correspondence gate: a score maximum far from the guess is no refinement of it. Unset: no
  /// bound.
  std::optional<double> divergence_rotation_deg = 45.0;
  std::optional<double> divergence_extent_fraction = 0.5;
};

/// The d1, d2 constants above for an outlier ratio and a resolution (d3 does not affect the optimum).
struct NdtScoreConstants {
  double d1 = 0;
  double d2 = 0;
};
NdtScoreConstants ndt_score_constants(double outlier_ratio, double resolution_m);

/// Score of one point against one Gaussian and its derivatives with respect to xi (T <- exp(xi) T) at xi = 0:
/// f = d1 exp(-d2 q^T A q / 2), q = T x - mu, A = S^-1; g = df/dxi (eq. (6.12)), H = d2f/dxi2 (eq. (6.13), with the
/// second derivative of the transformed point).
void ndt_point_score(const Eigen::Isometry3d& T, const Eigen::Vector3d& x, const Eigen::Vector3d& mu,
                     const Eigen::Matrix3d& A, const NdtScoreConstants& constants, double& f, Vector6d& g,
                     Matrix6d& H);

/// The voxel Gaussians of a target (centred coordinates of the problem's target). Immutable after construction.
class NdtVoxelMap {
 public:
  /// At most this many Gaussians are near a point (the 3 x 3 x 3 block).
  static constexpr std::size_t kMaxNear = 27;
  using NearCells = std::array<std::uint32_t, kMaxNear>;

  NdtVoxelMap(const RegistrationCloud& target, const NdtOptions& options);

  std::size_t size() const { return mean_.size(); }
  double resolution_m() const { return resolution_; }
  /// The Gaussian whose cell contains p (centred target coordinates), or kNoMatch.
  std::uint32_t lookup(const Eigen::Vector3d& p) const;
  /// The Gaussians near p, in a fixed order: with `neighbours`, those of p's cell and its 26 neighbours whose mean
  /// lies within one cell edge of p; otherwise p's own cell's. Returns how many were written to `out`.
  std::size_t near(const Eigen::Vector3d& p, bool neighbours, NearCells& out) const;
  /// Of the Gaussians near p, the one with the smallest Mahalanobis distance to p (ties: the first), or kNoMatch.
  std::uint32_t find(const Eigen::Vector3d& p, bool neighbours) const;
  const Eigen::Vector3d& mean(std::uint32_t k) const { return mean_[k]; }
  const Eigen::Matrix3d& information(std::uint32_t k) const { return information_[k]; }  ///< S^-1
  /// Unit eigenvector of the smallest eigenvalue of the cell's covariance: the normal of a flat cell.
  const Eigen::Vector3d& normal(std::uint32_t k) const { return normal_[k]; }

 private:
  static std::uint64_t key(std::int64_t i, std::int64_t j, std::int64_t k);
  std::uint32_t lookup_cell(std::int64_t i, std::int64_t j, std::int64_t k) const;
  double resolution_;
  std::vector<Eigen::Vector3d> mean_;
  std::vector<Eigen::Matrix3d> information_;
  std::vector<Eigen::Vector3d> normal_;
  // Open-addressing hash of cell keys -> Gaussian index (power-of-two table, linear probing).
  std::vector<std::uint64_t> slot_key_;
  std::vector<std::uint32_t> slot_value_;
  std::uint64_t slot_mask_ = 0;
};

/// The NDT association: each transformed source point -> the best-fitting Gaussian near it (NdtVoxelMap::find), for
/// the loop's statistics, rejectors and kernels; the model scores the point against every Gaussian near it.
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
  /// Keeps a reference to the map; it must outlive the model. Throws recal::Error (kUsage) for invalid options.
  NdtModel(const NdtVoxelMap& map, const NdtOptions& options);
  std::string name() const override { return "ndt"; }
  ProblemAttributes attributes() const override { return {}; }
  /// The Mahalanobis distance to the associated Gaussian [standard deviations].
  void residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                      const Correspondences& pairs, int num_threads, std::vector<double>& sizes) const override;
  /// H, b and cost of the score over the matched source points (cost = score, negative; lower is better).
  void linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const Correspondences& pairs,
                 const std::vector<double>& weights, int num_threads, LinearSystem& system) const override;
  /// The Newton direction (reversed where it climbs) and a More-Thuente line search along it, bounded by
  /// step_size_m, on the score of the matched points. No step when the line search finds no lower score.
  bool update(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const LinearSystem& system,
              const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
              Eigen::Isometry3d& T_next) const override;
  /// The inverse of the score Hessian (Laplace approximation of the NDT likelihood), positive part only.
  Matrix6d covariance(const LinearSystem& system, double length_scale_m) const override;
  /// H is the score's Hessian: the loop checks that it pins every direction down at the pose returned.
  bool exact_hessian() const override { return true; }

  /// Score and gradient (xi at T) of the points matched in `pairs`, each against the Gaussians near it at T.
  void score(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const Correspondences& pairs,
             const std::vector<double>& weights, int num_threads, double& value, Vector6d& gradient) const;

 private:
  const NdtVoxelMap& map_;
  NdtOptions options_;
  NdtScoreConstants constants_;
  LineSearchOptions line_search_;
  mutable std::vector<double> partial_sums_;
};

/// Point-to-plane distance of each source point to the plane of its associated NDT cell (mean, normal()):
/// r = n . (T x - mu), J = n^T [-[p]x, I]. What the geometry of the cells constrains, whatever the score's state:
/// register_clouds hands it to the loop as NDT's degeneracy model.
class NdtCellPlaneModel final : public ResidualModel {
 public:
  /// Keeps a reference to the map; it must outlive the model.
  explicit NdtCellPlaneModel(const NdtVoxelMap& map) : map_(map) {}
  std::string name() const override { return "ndt_cell_planes"; }
  ProblemAttributes attributes() const override { return {}; }
  void residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                      const Correspondences& pairs, int num_threads, std::vector<double>& sizes) const override;
  void linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred, const Correspondences& pairs,
                 const std::vector<double>& weights, int num_threads, LinearSystem& system) const override;

 private:
  const NdtVoxelMap& map_;
  mutable std::vector<double> partial_sums_;
};

}  // namespace recal
