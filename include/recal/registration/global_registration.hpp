#pragma once
// Global (coarse) registration without an initial guess: for clouds whose relative pose may be anything (the source
// study's bunny tests go to 4 m and 90 degrees; a camera knocked far off its mount).
//
//   scale:      voxel_m, or derived from the clouds' point spacing and size (auto_voxel_m)
//   each cloud: voxel grid (voxel_m) -> normals (towards the cloud's viewpoint, or consistently oriented where
//               none is known) -> FPFH (Rusu et al. 2009)
//   matching:   nearest neighbours in the 33-D descriptor space, kept when mutual
//   pose:       RANSAC with the 3-point Umeyama solver and edge-length pre-checks (ransac.hpp)
//   verdict:    fitness = fraction of the downsampled source points that land within inlier_threshold_m of a
//               downsampled target point
//
// The result is coarse (about one voxel): refine it with the registration loop, using T_target_source as the
// initial guess. Deterministic for a seed and independent of num_threads. With the defaults (derived scale,
// consistently oriented normals) the result does not depend on where the clouds sit: a copy moved by metres is
// registered as it is at the origin, up to the voxel grid's anchoring at the origin of each cloud's frame.
//
// Frames: T_target_source maps source coordinates into the target frame (p_target = T * p_source). Units: metres.
// Thread-safety: pure functions of their arguments; concurrent calls are safe.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "recal/core/point_cloud.hpp"
#include "recal/registration/fpfh.hpp"
#include "recal/registration/fpfh_matching.hpp"
#include "recal/registration/ransac.hpp"

namespace recal {

struct GlobalRegistrationOptions {
  /// voxel_m's value that asks for the scale to be derived from the clouds (auto_voxel_m).
  static constexpr float kAutoVoxel = 0.0f;
  /// Sampling scale [m]: the voxel edge of the downsampling and the unit in which the lengths left at 0 below are
  /// chosen. It must be at least the clouds' point spacing (else normals and descriptors lack neighbours). A work
  /// cell seen by a Kinect-class camera: 2 cm (1 cm is about 7 times slower, see docs/GLOBAL_REGISTRATION.md); the
  /// Stanford bunny scans (6 mm spacing): 6 mm. kAutoVoxel (the default): auto_voxel_m() of the clouds.
  float voxel_m = kAutoVoxel;
  /// auto_voxel_m(): at least this many times the clouds' median nearest-neighbour distance ...
  float auto_spacing_factor = 1.0f;
  /// ... and large enough that the downsampled cloud keeps about this many points at most: descriptor matching
  /// costs about the square of the count (docs/GLOBAL_REGISTRATION.md, "Speed").
  std::size_t auto_max_points = 6000;
  bool downsample = true;           ///< false: use the clouds as they are (already sparse), voxel_m still sets scale
  float normal_radius_m = 0;        ///< neighbourhood of the normal fit [m]; 0: 2 x voxel_m
  int normal_k = 30;                ///< at most this many neighbours for a normal
  float feature_radius_m = 0;       ///< FPFH radius [m]; 0: 5 x voxel_m
  int feature_max_neighbors = 100;  ///< FPFH uses at most the closest this many neighbours (0: all)
  FeatureMatchOptions matching;     ///< mutual by default; its num_threads is replaced by num_threads below
  float inlier_threshold_m = 0;     ///< RANSAC inlier and fitness distance [m]; 0: 1.5 x voxel_m
  float min_sample_spread_m = 0;    ///< RANSAC sample spread [m]; 0: 2 x voxel_m
  /// RANSAC settings, used as given except inlier_threshold_m and min_sample_spread_m, which come from the two
  /// fields above. The defaults suit feature matches: many draws, a consensus of at least 10 that chance does not
  /// explain (max_false_alarms).
  RansacOptions ransac = default_ransac();
  /// Where each cloud was seen from, for the register_global overload that takes plain clouds: the sensor centre in
  /// that cloud's frame [m] (a depth camera's cloud in its own frame: the origin; a scan whose scanner position is
  /// known). Both set: each cloud's normals point towards its viewpoint. Both unset (the default): both clouds'
  /// normals are oriented consistently (NormalOrientation::kConsistent, geometry/normals.hpp), which moves with
  /// the clouds; a fixed point would not (the origin of a cloud moved 2.6 m away lies on another side of it).
  /// One alone is misuse: the two clouds must be oriented by the same rule.
  std::optional<Eigen::Vector3f> source_viewpoint;
  std::optional<Eigen::Vector3f> target_viewpoint;
  int num_threads = 1;              ///< OpenMP threads for normals, descriptors and matching

  static RansacOptions default_ransac() {
    RansacOptions r;
    r.max_iterations = 100000;
    r.confidence = 0.999;
    r.min_inliers = 10;
    r.max_false_alarms = 1e-6;
    return r;
  }
};

/// A cloud ready for global registration: downsampled, with normals, and its descriptors (column i describes
/// cloud.points[i]). Compute it once for a reference cloud that many frames are registered against.
struct FeatureCloud {
  PointCloud cloud;
  FpfhFeatures features;
  float voxel_m = 0;  ///< the sampling scale it was prepared at [m]
};

/// The sampling scale kAutoVoxel stands for [m]: the larger of
///  - auto_spacing_factor x the median distance from a point to its nearest neighbour, over up to 1000 valid points
///    spread evenly through the cloud: every neighbourhood then holds points (the bunny scans, sampled every 6 mm,
///    get 6 mm, the scale at which bun0 -> bun4 is reliable), and
///  - the voxel edge at which the voxel grid keeps about auto_max_points points (the count of occupied voxels,
///    scaled as a surface's, 1 / edge^2, and counted again, at most five times): a 512 x 424 Kinect v2 frame of a
///    work cell, 3-4 mm between points, gets 2-3 cm, where matching takes a tenth of a second and not tens of
///    seconds.
/// Deterministic. Throws recal::Error for a cloud with fewer than two distinct valid points.
float auto_voxel_m(const PointCloud& cloud, const GlobalRegistrationOptions& options = {});

/// Downsamples `cloud` (invalid points dropped) at options.voxel_m (auto_voxel_m(cloud) for kAutoVoxel: prepare
/// the clouds of one registration at one scale, e.g. the reference's FeatureCloud::voxel_m), estimates normals
/// oriented towards `viewpoint` [m, cloud frame] (unset: consistently, see GlobalRegistrationOptions) and computes
/// FPFH. Throws recal::Error for an empty or inconsistent cloud or out-of-range options.
FeatureCloud prepare_feature_cloud(const PointCloud& cloud, const std::optional<Eigen::Vector3f>& viewpoint,
                                   const GlobalRegistrationOptions& options = {});

enum class GlobalRegistrationStatus {
  kSuccess,
  kTooFewFeatures,  ///< a cloud has fewer descriptors than ransac.min_inliers (too small, too sparse, no normals)
  kTooFewMatches,   ///< fewer feature matches than ransac.min_inliers
  kNoConsensus,     ///< no pose on which ransac.min_inliers matches agree beyond what chance explains
};

/// "success", "too_few_features", "too_few_matches", "no_consensus".
const char* to_string(GlobalRegistrationStatus status);

struct GlobalRegistrationResult {
  GlobalRegistrationStatus status = GlobalRegistrationStatus::kNoConsensus;
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();  ///< identity unless success
  float voxel_m = 0;                    ///< the sampling scale used [m]
  std::size_t num_source_points = 0;    ///< after downsampling
  std::size_t num_target_points = 0;
  std::size_t num_source_features = 0;  ///< points with a descriptor
  std::size_t num_target_features = 0;
  std::size_t num_matches = 0;          ///< feature matches given to RANSAC
  std::size_t num_inliers = 0;          ///< matches consistent with T_target_source
  /// Fraction of the downsampled source points with a downsampled target point within inlier_threshold_m under
  /// T_target_source (as in Open3D's and the registration loop's fitness); low for small overlap.
  double fitness = 0;
  double inlier_rmse_m = 0;             ///< RMS distance of those point pairs [m]
  int ransac_iterations = 0;
  double log10_false_alarms = 0;        ///< RANSAC's significance of the consensus (ransac.hpp, step 6)

  bool success() const { return status == GlobalRegistrationStatus::kSuccess; }
};

/// Registers prepared clouds (prepare_feature_cloud with the same options). Lengths derived from the scale use the
/// scale the clouds were prepared at (the larger of the two, should they differ).
GlobalRegistrationResult register_global(const FeatureCloud& source, const FeatureCloud& target,
                                         const GlobalRegistrationOptions& options = {});

/// Prepares both clouds (with options.source_viewpoint and options.target_viewpoint) at one scale (for kAutoVoxel
/// the larger of the two clouds' auto_voxel_m) and registers them.
GlobalRegistrationResult register_global(const PointCloud& source, const PointCloud& target,
                                         const GlobalRegistrationOptions& options = {});

}  // namespace recal
