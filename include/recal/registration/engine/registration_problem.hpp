#pragma once
// A source and a target cloud made ready for the registration loop, and the centred frames the loop works in.
//
// Frames: the loop estimates T_target_source. Internally it works with centred coordinates s' = s - c_s and
// t' = t - c_t (c_s, c_t: centroids of the clouds, each in its own frame), so it estimates
//   T'_target_source = Translation(-c_t) * T_target_source * Translation(c_s),
// and its perturbations T' <- exp(xi') T' rotate about the target centroid. to_centred()/from_centred() convert.
//
// Thread-safety: immutable after construction.

#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "recal/core/pose.hpp"
#include "recal/registration/engine/registration_cloud.hpp"

namespace recal {

struct ProblemAttributes {
  CloudAttributes source;
  CloudAttributes target;
  /// Keep an organized target as a pixel grid (projective association needs it).
  bool target_grid = false;
  float plane_epsilon = 1e-3f;  ///< regularisation when covariances are derived from normals
};

class RegistrationProblem {
 public:
  /// Copies what the attributes ask for out of both clouds. Throws recal::Error when a requested attribute is
  /// missing or a cloud is inconsistent; an empty cloud is accepted (the loop then reports too few
  /// correspondences).
  RegistrationProblem(const PointCloud& source, const PointCloud& target, const ProblemAttributes& attributes);
  /// The same with a target made ready before by make_target() with the same attributes: a reference registered
  /// against many times is laid out once, not per registration.
  RegistrationProblem(const PointCloud& source, std::shared_ptr<const RegistrationCloud> target,
                      const ProblemAttributes& attributes);
  /// `target` in the layout a problem with `attributes` reads it in, centred on its mean.
  static std::shared_ptr<const RegistrationCloud> make_target(const PointCloud& target,
                                                              const ProblemAttributes& attributes);

  const RegistrationCloud& source() const { return source_; }
  const RegistrationCloud& target() const { return *target_; }
  const std::shared_ptr<const RegistrationCloud>& shared_target() const { return target_; }

  /// RMS distance of the source points from their centroid [m] (at least 1 mm): the length that makes rotation
  /// and translation comparable (rotation [rad] x length = displacement [m]).
  double length_scale_m() const { return length_scale_m_; }

  Eigen::Isometry3d to_centred(const Eigen::Isometry3d& T_target_source) const;
  Eigen::Isometry3d from_centred(const Eigen::Isometry3d& T_centred) const;

  /// xi = A xi' maps a perturbation of the centred pose to the same perturbation of T_target_source
  /// (A = [[I, 0], [skew(c_t), I]]); Hessians transform as A^-T H' A^-1, covariances as A S' A^T.
  Matrix6d centred_to_target_tangent() const;

 private:
  RegistrationCloud source_;
  std::shared_ptr<const RegistrationCloud> target_;
  double length_scale_m_ = 1.0;
};

}  // namespace recal
