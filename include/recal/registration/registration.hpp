#pragma once
// register_clouds(): the registration engine with plain-value settings, for the pipeline and the CLI.
//
// It turns RegistrationSettings into the loop's pieces (engine/registration_loop.hpp), runs the optional coarse-to-fine
// schedule and returns one RegistrationResult. Methods:
//   icp        point-to-point (Besl & McKay 1992), closed-form update
//   nicp       point-to-plane (Chen & Medioni 1991), needs target normals
//   gicp       plane-to-plane (Segal et al. 2009), needs covariances or normals in both clouds
//   ndt        point-to-distribution (Biber & Strasser 2003; Magnusson 2009), voxel Gaussians of the target
//   symmetric  symmetric point-to-plane (Rusinkiewicz 2019), needs normals in both clouds
// Association: kd-tree nearest neighbour (any cloud) or projective (organized target + its camera intrinsics);
// NDT always uses its voxel lookup.
//
// Units: metres, radians inside; degrees only in fields named _deg. Frames: T_target_source maps source
// coordinates into the target frame. Thread-safety: register_clouds is reentrant; results do not depend on
// num_threads (bitwise).

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "recal/core/intrinsics.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/registration/convergence.hpp"
#include "recal/registration/engine/ndt.hpp"
#include "recal/registration/engine/registration_problem.hpp"
#include "recal/registration/registration_result.hpp"
#include "recal/registration/robust_kernel.hpp"

namespace recal {

enum class RegistrationMethod { kIcp, kNicp, kGicp, kNdt, kSymmetric };

/// "icp", "nicp", "gicp", "ndt", "symmetric".
std::string to_string(RegistrationMethod method);
/// Inverse of to_string; also accepts "point_to_point", "point_to_plane", "plane_to_plane". Throws recal::Error
/// (kUsage) for other names.
RegistrationMethod parse_registration_method(const std::string& name);
/// to_string of every method, in the order above (a CLI's choices).
std::vector<std::string> registration_method_names();

enum class AssociationKind {
  kKdTree,      ///< nearest neighbour in 3D
  kProjective,  ///< project into the organized target's pixel grid (needs target_intrinsics)
};
/// "kdtree", "projective".
std::string to_string(AssociationKind kind);
/// Inverse of to_string; throws recal::Error (kUsage) for other names.
AssociationKind parse_association_kind(const std::string& name);
std::vector<std::string> association_kind_names();

/// Rejectors, applied in this order when set (see rejectors.hpp).
struct RejectionSettings {
  std::optional<double> max_distance_m;         ///< fixed distance
  std::optional<double> median_factor;          ///< median distance x factor
  double median_min_distance_m = 0.0;           ///< floor of the median gate [m]
  bool one_to_one = false;                      ///< duplicate matches: keep the closest pair per target point
  std::optional<double> max_normal_angle_deg;   ///< normal angle (needs normals in both clouds)
  std::optional<double> trimmed_keep_fraction;  ///< keep the best fraction in (0, 1]
  /// Drop source points outside the target camera's view (target_intrinsics and T_camera_target, at each level's
  /// resolution): surfaces only the source frame saw.
  bool target_view = false;
};

/// One level of a coarse-to-fine schedule; levels run in the order given, each starting from the previous result.
struct ScheduleLevel {
  /// Organized clouds: use every 2^pyramid_level-th pixel of both clouds in each direction (intrinsics scaled).
  int pyramid_level = 0;
  /// Unset: the settings' max_correspondence_distance_m.
  std::optional<double> max_correspondence_distance_m;
  /// Unset: criteria.max_iterations.
  std::optional<int> max_iterations;
  /// NDT only; unset: ndt.resolution_m. Coarse cells first widen NDT's basin (Magnusson 2009, sec. 6.3).
  std::optional<double> ndt_resolution_m;
  /// > 0: voxel-grid both clouds at this edge [m] first (geometry/filters.hpp; the result is unorganized, so not
  /// with projective association).
  double voxel_m = 0;

  /// Unset: pyramid_level. A source level above the target's subsamples only the source (every
  /// 2^source_pyramid_level-th pixel): projective association still looks each point up in the finer target image,
  /// so fewer points cost proportionally less time without coarsening the surface they are fitted to.
  std::optional<int> source_pyramid_level;

  /// In field order, so ScheduleLevel{pyramid, gate, iterations} reads as before voxel levels existed.
  ScheduleLevel(int pyramid = 0, std::optional<double> gate_m = std::nullopt,
                std::optional<int> iterations = std::nullopt, std::optional<double> ndt_cell_m = std::nullopt,
                double voxel_edge_m = 0)
      : pyramid_level(pyramid),
        max_correspondence_distance_m(gate_m),
        max_iterations(iterations),
        ndt_resolution_m(ndt_cell_m),
        voxel_m(voxel_edge_m) {}
};

struct RegistrationSettings {
  RegistrationMethod method = RegistrationMethod::kNicp;
  AssociationKind association = AssociationKind::kKdTree;
  double max_correspondence_distance_m = 0.05;  ///< association gate [m]
  bool mutual = false;                          ///< kd-tree only: reciprocal matches only

  /// Projective association: the target camera, and the target cloud's pose in it (identity when the target is in
  /// the camera frame, as backprojection leaves it).
  std::optional<Intrinsics> target_intrinsics;
  Eigen::Isometry3d T_camera_target = Eigen::Isometry3d::Identity();
  int projective_window_radius_px = 0;

  NdtOptions ndt;
  float plane_epsilon = 1e-3f;  ///< GICP: regularisation when covariances are derived from normals
  /// When the method needs normals (nicp, symmetric, the normal-angle rejector; gicp without covariances) and a
  /// cloud has none, estimate them with `normals` (geometry/normals.hpp; viewpoint: the origin of each cloud's frame,
  /// the camera for backprojected clouds; normals.orientation = kConsistent for clouds seen from elsewhere or from
  /// nowhere known). false: missing normals are an error.
  bool estimate_missing_normals = true;
  NormalOptions normals;

  RejectionSettings rejection;
  std::string kernel;           ///< "", "huber", "cauchy", "tukey", "geman_mcclure"
  KernelScale kernel_scale;
  ConvergenceCriteria criteria;
  std::vector<ScheduleLevel> schedule;  ///< empty: one level at full resolution
  std::size_t min_correspondences = 10;
  double degeneracy_threshold = 1e-2;   ///< relative eigenvalue below which a direction counts as unconstrained
  int num_threads = 1;
  std::size_t min_points_per_thread = 20000;  ///< see LoopSettings
  bool keep_trace = false;

  /// Throws recal::Error (kUsage) for inconsistent settings.
  void validate() const;
};

/// Registers `source` onto `target` starting from `initial_T_target_source`. Throws recal::Error for bad input
/// (a method's normals or covariances missing, projective association without an organized target or intrinsics,
/// invalid settings); every outcome decided by the data is the result's status.
RegistrationResult register_clouds(const PointCloud& source, const PointCloud& target,
                                   const RegistrationSettings& settings,
                                   const Eigen::Isometry3d& initial_T_target_source = Eigen::Isometry3d::Identity());

class ProjectiveTargetRows;  // projective_associator.hpp

/// A target made ready once for many registrations with settings of one method, association and schedule (only
/// the schedule's pyramid_level and voxel_m matter; gates, iterations, kernels and criteria may differ per call; a
/// schedule of the first levels alone, a quick look at the coarse levels, fits too):
/// the level clouds in the loop's layout, with normals estimated where the method needs them. A reference frame
/// that current frames are registered against again and again pays for this once.
/// Thread-safety: immutable after construction; any number of concurrent register_clouds may share it.
class PreparedTarget {
 public:
  /// Throws recal::Error as register_clouds does for the same target and settings.
  PreparedTarget(const PointCloud& target, const RegistrationSettings& settings);

  /// Whether registrations with `settings` can use this target (the same method, association and attributes, and a
  /// schedule whose levels are the first ones it was prepared for); register_clouds throws recal::Error (kUsage)
  /// otherwise.
  bool fits(const RegistrationSettings& settings) const;
  /// The cloud of schedule level k in the loop's layout.
  const std::shared_ptr<const RegistrationCloud>& level(std::size_t k) const { return levels_.at(k); }
  /// Level k's pixels in the camera frame for projective association (nullptr for other associations).
  const std::shared_ptr<const ProjectiveTargetRows>& projective_rows(std::size_t k) const {
    return projective_rows_.at(k);
  }
  /// Whether the cloud it was prepared from had normals (it decides which attributes a method reads).
  bool target_has_normals() const { return target_normals_; }

 private:
  RegistrationMethod method_;
  AssociationKind association_;
  bool target_normals_ = false;
  ProblemAttributes attributes_;
  std::vector<std::pair<int, double>> level_keys_;  ///< pyramid_level, voxel_m per schedule level
  std::vector<std::shared_ptr<const RegistrationCloud>> levels_;
  std::vector<std::shared_ptr<const ProjectiveTargetRows>> projective_rows_;
};

/// register_clouds against a prepared target (the same results as with the cloud it was prepared from).
RegistrationResult register_clouds(const PointCloud& source, const PreparedTarget& target,
                                   const RegistrationSettings& settings,
                                   const Eigen::Isometry3d& initial_T_target_source = Eigen::Isometry3d::Identity());

/// Every `step`-th pixel of an organized cloud in each direction (rows and columns), attributes kept: the pyramid
/// level of a coarse-to-fine schedule. Throws recal::Error (kUsage) for an unorganized cloud or step < 1.
PointCloud subsample_grid(const PointCloud& organized, int step);
/// The intrinsics of subsample_grid(cloud, step): pixel (u, v) of the result is pixel (step u, step v) of the input.
Intrinsics subsample_intrinsics(const Intrinsics& intrinsics, int step);

}  // namespace recal
