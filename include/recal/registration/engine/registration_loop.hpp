#pragma once
// The one registration loop that every method runs (docs/REGISTRATION.md, "The loop"):
//
//   repeat:  associate -> reject -> linearise with the robust kernel's weights (IRLS; H, b in double, centred)
//            -> update (solve and T' <- exp(xi) T', or the model's own step) -> convergence criteria
//   then:    associate and reject once more at the final pose for the result's statistics, H, covariance and
//            degeneracy report.
//
// A method is a set of pieces (associator, residual model, rejectors, kernel); adding a method means writing a
// piece, never editing this loop. The loop allocates its buffers once per run; nothing is allocated per point.
// Results are bitwise identical for any num_threads.

#include <Eigen/Geometry>
#include <vector>

#include "recal/registration/engine/associator.hpp"
#include "recal/registration/convergence.hpp"
#include "recal/registration/engine/registration_problem.hpp"
#include "recal/registration/registration_result.hpp"
#include "recal/registration/engine/rejectors.hpp"
#include "recal/registration/engine/residual_model.hpp"
#include "recal/registration/robust_kernel.hpp"

namespace recal {

/// The pieces of one run: run_registration_loop writes their scratch (residual_model.hpp), so a set of pieces
/// serves one run at a time.
struct RegistrationPieces {
  const Associator* associator = nullptr;  ///< required
  const ResidualModel* model = nullptr;    ///< required
  std::vector<const Rejector*> rejectors;  ///< applied in order
  const RobustKernel* kernel = nullptr;    ///< nullptr: plain least squares
  KernelScale kernel_scale;
  /// Whose H the degeneracy report analyses (nullptr: the model's own). Point-to-point ICP's H constrains every
  /// translation by construction, so callers pass a point-to-plane model when the target has normals; NDT's score
  /// Hessian is weak far from the optimum whatever the geometry, so NDT passes the point-to-plane information of its
  /// cells (NdtCellPlaneModel).
  const ResidualModel* degeneracy_model = nullptr;
};

struct LoopSettings {
  ConvergenceCriteria criteria;
  std::size_t min_correspondences = 10;  ///< fewer pairs after rejection stop the run (at least 6)
  double degeneracy_threshold = 1e-2;    ///< see degeneracy.hpp
  int num_threads = 1;
  /// Each thread gets at least this many source points, else fewer threads run: a parallel region costs
  /// microseconds to open and far more when other work keeps the cores busy. Results do not depend on it.
  std::size_t min_points_per_thread = 20000;
  bool keep_trace = false;
  int level = 0;                          ///< written into trace records
};

/// Runs the loop from `initial_T_target_source`. Throws recal::Error (kUsage) for missing pieces or invalid
/// settings; everything the data decides is in the result's status.
RegistrationResult run_registration_loop(const RegistrationProblem& problem, const RegistrationPieces& pieces,
                                         const Eigen::Isometry3d& initial_T_target_source,
                                         const LoopSettings& settings);

}  // namespace recal
