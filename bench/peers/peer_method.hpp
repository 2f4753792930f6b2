#pragma once
// What every registration method in the peer comparison gets and returns, so that PCL, Open3D and recal run on the
// same clouds with the same correspondence gate, iteration budget and initial guess.
//
// Units: metres; degrees only in fields named _deg. Frames: T_target_source maps source coordinates into the
// target frame.

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "recal/core/intrinsics.hpp"
#include "recal/core/point_cloud.hpp"

namespace recal::peers {

/// One registration problem. `source` and `target` are unorganized, every point finite with a unit normal and a
/// GICP covariance (all computed once, before any timing, and handed to every library alike).
struct PeerCase {
  std::string name;         ///< short key, e.g. "workcell_3cm"
  std::string description;  ///< what the clouds are, for the report
  PointCloud source, target;
  /// The same frames as organized clouds (pixel grid kept), for recal's projective association; empty otherwise.
  PointCloud organized_source, organized_target;
  std::optional<Intrinsics> target_intrinsics;
  Eigen::Isometry3d initial_T_target_source = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d truth_T_target_source = Eigen::Isometry3d::Identity();
  double max_correspondence_distance_m = 0.05;  ///< every point method's association gate
  double ndt_resolution_m = 0.1;                ///< NDT cell edge (PCL and recal)
  /// Cell edges of an extra recal NDT row that runs them coarse to fine (empty: no such row).
  std::vector<double> ndt_coarse_to_fine_m;
};

/// The iteration budget and stopping rule, the same for every method of a run.
struct RunBudget {
  int max_iterations = 30;
  /// true: every convergence test is switched off, each method runs exactly max_iterations iterations (the speed
  /// comparison). false: each library stops by its own test with the thresholds below, as far as its API has them.
  bool fixed = true;
  double translation_epsilon_m = 1e-5;  ///< converged once an update moves less than this ...
  double rotation_epsilon_deg = 1e-3;   ///< ... and rotates less than this
};

/// One timed registration.
struct PeerRun {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  int iterations = -1;  ///< -1 where the library does not report it
  double cpu_ms = 0;    ///< CPU time of the whole process during the call (all threads) [ms]
  double wall_ms = 0;   ///< wall-clock time of the call [ms]
};

/// A registration method of one library. prepare() converts the case into the library's types (not timed); run()
/// times what a user of that library calls to register the prepared clouds (search structures, per-call set-up and
/// the iterations; the normals and covariances given in the case are not recomputed anywhere).
class PeerMethod {
 public:
  virtual ~PeerMethod() = default;
  virtual std::string library() const = 0;      ///< "PCL", "Open3D", "recal"
  virtual std::string name() const = 0;         ///< the class or function a user would call, with its options
  virtual std::string counterpart() const = 0;  ///< the recal method it is compared with: icp, nicp, gicp, ...
  /// True for the recal row that the ratios of its counterpart's rows divide by (kd-tree association, like the
  /// peers').
  virtual bool reference() const { return false; }
  /// False where the method cannot run on the case (e.g. projective association without an organized frame).
  virtual bool applies(const PeerCase&) const { return true; }
  virtual void prepare(const PeerCase& peer_case) = 0;
  virtual PeerRun run(const PeerCase& peer_case, const RunBudget& budget) = 0;
  /// Iterations of one untimed run, for libraries that do not report them from run() (-1: unknown).
  virtual int count_iterations(const PeerCase&, const RunBudget&) { return -1; }
};

using PeerMethods = std::vector<std::unique_ptr<PeerMethod>>;

PeerMethods make_recal_methods();
PeerMethods make_pcl_methods();
PeerMethods make_open3d_methods();

/// Measures the CPU time of the process and the wall time between construction and stop().
class CallTimer {
 public:
  CallTimer();
  /// Fills run.cpu_ms and run.wall_ms.
  void stop(PeerRun& run) const;

 private:
  double cpu_start_s_;
  double wall_start_s_;
};

}  // namespace recal::peers
