#pragma once
// The residual model piece of the registration loop: what a method minimises over the current pairs, its
// linearisation, and how a solved step updates the estimate. Called once per iteration on the whole batch.
//
// Convention (every model): perturbations act on the left of the centred estimate, T' <- exp(xi) T', with
// xi = [w; v] (rotation [rad], translation [m]) as in core/pose.hpp. A least-squares model accumulates, in double,
//   H = sum_i w_i J_i^T J_i,   b = sum_i w_i J_i^T r_i,   cost = 1/2 sum_i w_i |r_i|^2,
// and the default update solves H xi = -b (Gauss-Newton) and applies T' <- exp(xi) T'. A model may replace the
// update (closed form for point-to-point, the symmetric rotation split of Rusinkiewicz 2019, Newton with a line
// search for NDT).
//
// Results must not depend on num_threads: models sum fixed blocks of source elements and add the block sums in
// block order (see the "bitwise identical for any thread count" note in docs/REGISTRATION.md).
// Thread-safety: a piece of the loop (model, associator, rejector) belongs to one registration. register_clouds
// builds its own pieces for every call and level, and the loop calls them from one thread (they parallelise
// inside, over fixed blocks). Their const methods write scratch buffers kept between iterations (mutable, so the
// loop allocates nothing per iteration): const here does not mean shareable, and one piece object must never serve
// two registrations at once. Results never depend on what the scratch held before.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "recal/core/pose.hpp"
#include "recal/registration/engine/correspondences.hpp"
#include "recal/registration/engine/registration_problem.hpp"
#include "recal/registration/robust_kernel.hpp"

namespace recal {

/// The linearised problem of one iteration, in the centred frame.
struct LinearSystem {
  Matrix6d H = Matrix6d::Zero();  ///< sum w J^T J (Gauss-Newton models) or the Hessian of the score (NDT)
  Vector6d b = Vector6d::Zero();  ///< gradient of the cost at xi = 0
  double cost = 0;                ///< 1/2 sum w |r|^2 (or the NDT score)
  double num_residuals = 0;       ///< scalar residuals that entered (pairs x residual dimension)
  std::size_t num_pairs = 0;      ///< pairs with positive weight
};

class ResidualModel {
 public:
  virtual ~ResidualModel() = default;
  virtual std::string name() const = 0;
  /// Attributes the model reads from the clouds (normals, covariances).
  virtual ProblemAttributes attributes() const = 0;

  /// Residual size per source element at pose T (0 for unmatched), the quantity robust kernels see: [m] for
  /// point-to-point (|T s - t|), point-to-plane and symmetric (distance along the normal); standard deviations of the
  /// combined covariance for GICP and NDT (sqrt of the Mahalanobis form).
  virtual void residual_sizes(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                              const Correspondences& pairs, int num_threads, std::vector<double>& sizes) const = 0;

  /// H, b and cost at pose T. `weights` is empty (all 1) or holds one weight per source element.
  virtual void linearise(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                         const Correspondences& pairs, const std::vector<double>& weights, int num_threads,
                         LinearSystem& system) const = 0;

  /// One IRLS iteration's linearisation (Zhang 1997): the weights w_i = kernel.weight(size_i, c) at pose T, with c
  /// fixed or adaptive as `scale` says (robust_kernel.hpp), written to `weights` (one per source element, for
  /// update() and the covariance, which must see the same weights), then H, b and cost as linearise() with them.
  /// Without a kernel `weights` is cleared (all 1). Returns c (0 without a kernel).
  /// Default: residual_sizes(), the kernel's batch weights, linearise(). A model with a vectorised inner loop
  /// forms each weight where it forms the residual, in one pass over the pairs.
  virtual double linearise_reweighted(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                                      const Correspondences& pairs, const RobustKernel* kernel,
                                      const KernelScale& scale, int num_threads, std::vector<double>& weights,
                                      LinearSystem& system) const;

  /// The next estimate. Default: Gauss-Newton (solve_step) and T' <- exp(xi) T'. Returns false when no finite
  /// step exists.
  virtual bool update(const RegistrationProblem& problem, const Eigen::Isometry3d& T_centred,
                      const LinearSystem& system, const Correspondences& pairs, const std::vector<double>& weights,
                      int num_threads, Eigen::Isometry3d& T_next) const;

  /// Whether H is the exact Hessian of the cost (Newton, as NDT) rather than the Gauss-Newton J^T W J. The loop
  /// then also requires H to pin down every direction at the pose returned, which holds at a minimum of the cost,
  /// and reports kNotConverged where it does not while the geometry (degeneracy report) does.
  virtual bool exact_hessian() const { return false; }

  /// Covariance of xi at the solution (centred frame). Default: sigma^2 H^+ with the residual variance
  /// sigma^2 = 2 cost / (num_residuals - 6) (Gauss-Newton / Laplace approximation). Directions the data does not
  /// constrain get no variance here: read them from the degeneracy report.
  virtual Matrix6d covariance(const LinearSystem& system, double length_scale_m) const;

  /// Solves H xi = -b in the scale-normalised space (rotation scaled by `length_scale_m`), dropping directions whose
  /// eigenvalue is below 1e-9 of the largest (no step where the data says nothing). False if not finite.
  static bool solve_step(const LinearSystem& system, double length_scale_m, Vector6d& xi);

 private:
  mutable std::vector<double> sizes_;              // linearise_reweighted(): every pair's residual size
  mutable std::vector<std::uint32_t> sample_;      // the pairs that set the adaptive scale
  mutable std::vector<double> sample_sizes_;
};

}  // namespace recal
