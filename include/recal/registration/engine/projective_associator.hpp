#pragma once
// Projective association for an organized target (the fast path for depth cameras; Blais & Levine 1995, Rusinkiewicz
// & Levoy 2001 "reverse calibration"): the transformed source point is projected into the target's pixel grid with
// the target camera's intrinsics, and paired with the target point at that pixel, or with the closest one in a small
// window around it. No search structure: one projection and a few memory reads per point.
//
// The target must have the grid layout (ProblemAttributes::target_grid) and its grid must be the camera's pixel
// grid (width x height of `intrinsics`). T_camera_target maps the target cloud's frame into the camera frame (the
// identity when the target was backprojected and left in the camera frame).

#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "recal/core/intrinsics.hpp"
#include "recal/registration/engine/associator.hpp"
#include "recal/registration/engine/registration_problem.hpp"

namespace recal {

struct ProjectiveAssociationOptions {
  Intrinsics intrinsics;  ///< the target camera (distortion is applied when present)
  Eigen::Isometry3d T_camera_target = Eigen::Isometry3d::Identity();
  double max_distance_m = 0.05;  ///< pairs farther apart (3D Euclidean) are not formed [m]
  int window_radius_px = 0;      ///< 0: the projected pixel only; r: the closest in a (2r+1)^2 window
};

/// The target's pixels in its camera's frame as 16-byte rows (x y z 0; NaN where empty), the layout the
/// association reads: distances are the same in any frame, so one transform per source point serves both the
/// projection and the distance gate. Made once per target and camera pose (PreparedTarget keeps one per level).
/// Thread-safety: immutable after construction; any number of associators and threads may read one.
class ProjectiveTargetRows {
 public:
  ProjectiveTargetRows(std::shared_ptr<const RegistrationCloud> target, const Eigen::Isometry3d& T_camera_target);

  /// Whether these are the rows of `target` seen from `T_camera_target`.
  bool made_for(const RegistrationCloud& target, const Eigen::Isometry3d& T_camera_target) const;
  const float* data() const { return rows_.data(); }

 private:
  std::shared_ptr<const RegistrationCloud> target_;  ///< kept alive, so made_for's identity test stays sound
  Eigen::Isometry3d T_camera_target_;
  std::vector<float> rows_;
};

/// Thread-safety: a piece of one registration (associator.hpp).
class ProjectiveAssociator final : public Associator {
 public:
  /// Throws recal::Error (kUsage) unless the target has the grid layout with the intrinsics' size. Keeps a
  /// reference to `problem`. `rows`, when made for the problem's target and options.T_camera_target, are used
  /// instead of laying the target out again.
  ProjectiveAssociator(const RegistrationProblem& problem, const ProjectiveAssociationOptions& options,
                       std::shared_ptr<const ProjectiveTargetRows> rows = nullptr);

  std::string name() const override { return "projective"; }
  void associate(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& out) const override;

 private:
  const RegistrationProblem& problem_;
  ProjectiveAssociationOptions options_;
  std::shared_ptr<const ProjectiveTargetRows> rows_;
};

}  // namespace recal
