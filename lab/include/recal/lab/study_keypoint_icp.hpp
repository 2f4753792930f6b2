#pragma once
// The study's keypoint method, reproducibly (section 4.3): ICP (or NICP) on the lifted keypoint clouds of the
// reference and the current frame, without descriptors, from the identity, with the study's parameters:
// correspondences farther than 0.5 m rejected; stop on a relative transformation of 1e-8 (PCL's transformation
// epsilon, a squared translation: 1e-4 m), a relative rotation of 0.1 degree, or after 100 iterations; invalid
// pixels (lifting) and the floor (world z below -0.2 m with the frames' own calibrations, as the study's conditional
// filter did) removed. NICP needs normals: as in the study they come from the sparse keypoint cloud itself (k nearest
// keypoints), which is why it fared badly there.
//
// recal's own coarse stage is KeypointRegistration (descriptor matches or flow tracks + RANSAC); this function is
// the study's baseline to compare with. It calls the registration engine (register_clouds).
// Frames: T_reference_current maps the current camera frame into the reference camera frame.
// Thread-safety: a free function; concurrent calls are safe.

#include <Eigen/Geometry>
#include <optional>

#include "recal/features/keypoint_registration.hpp"
#include "recal/registration/registration.hpp"

namespace recal {

struct StudyKeypointIcpOptions {
  RegistrationMethod method = RegistrationMethod::kIcp;  ///< kIcp or kNicp, the two the study ran on keypoints
  double max_correspondence_m = 0.5;
  double translation_epsilon_m = 1e-4;  ///< PCL transformation epsilon 1e-8 m^2
  double rotation_epsilon_deg = 0.1;
  int max_iterations = 100;
  /// The study's floor cut (z = 0 at the table top), in each frame's world frame; unset: no cut.
  std::optional<double> floor_below_world_z_m = -0.2;
  int normal_neighbours = 10;  ///< NICP: keypoints per normal
  int num_threads = 1;
};

struct StudyKeypointIcpResult {
  RegistrationResult registration;  ///< the engine's full result (T_target_source = T_reference_current)
  Eigen::Isometry3d T_reference_current = Eigen::Isometry3d::Identity();
  std::size_t reference_points = 0;  ///< keypoints left after the floor cut
  std::size_t current_points = 0;
  double time_ms = 0;                ///< clouds, normals and registration

  /// The engine converged (a convergence criterion held); not proof that the pose is right - the study judged that
  /// by eye.
  bool converged() const { return registration.ok(); }
};

/// Registers current's lifted keypoints onto reference's. Throws recal::Error (kUsage) for a method other than ICP
/// or NICP; too few points is the result's status.
StudyKeypointIcpResult study_keypoint_icp(const KeypointFrame& reference, const KeypointFrame& current,
                                          const StudyKeypointIcpOptions& options = {},
                                          const Eigen::Isometry3d& initial_T_reference_current =
                                              Eigen::Isometry3d::Identity());

}  // namespace recal
