#pragma once
// Correspondence rejectors (step 2 of ICP; the taxonomy of Holz, Ichim, Tombari, Rusu & Behnke 2015, "Registration
// with the Point Cloud Library", sec. III-C, which the source study follows). Each is called once per iteration
// on the whole batch and only removes pairs (sets them to kNoMatch); they run in the order given.
//
// Results never depend on num_threads.
// Thread-safety: a rejector, like every piece of the loop (residual_model.hpp), belongs to one registration.
// register_clouds builds its own pieces for every call and level, and the loop calls them from one thread (they
// parallelise inside, over fixed blocks). Their const methods write scratch buffers kept between iterations
// (mutable, so the loop allocates nothing per iteration): const here does not mean shareable, and one rejector must
// never serve two registrations at once. Results never depend on what the scratch held before.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "recal/core/intrinsics.hpp"
#include "recal/registration/engine/correspondences.hpp"
#include "recal/registration/engine/registration_problem.hpp"

namespace recal {

class Rejector {
 public:
  virtual ~Rejector() = default;
  virtual std::string name() const = 0;
  virtual void reject(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& pairs) const = 0;
};

/// Fixed distance: drops pairs farther apart than `max_distance_m`.
class DistanceRejector final : public Rejector {
 public:
  explicit DistanceRejector(double max_distance_m);
  std::string name() const override { return "distance"; }
  void reject(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& pairs) const override;

 private:
  float max_distance_sq_;
};

/// Median distance: drops pairs farther apart than `factor` x the median pair distance of this iteration, so the
/// gate tightens as the estimate improves. `min_distance_m` keeps the gate from collapsing once aligned (noise).
class MedianDistanceRejector final : public Rejector {
 public:
  explicit MedianDistanceRejector(double factor, double min_distance_m = 0.0);
  std::string name() const override { return "median_distance"; }
  void reject(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& pairs) const override;

 private:
  double factor_;
  double min_distance_m_;
  mutable std::vector<float> scratch_;
};

/// Duplicate matches (one-to-one): when several source elements share a target element, only the closest pair
/// survives (ties: the lower source index).
class OneToOneRejector final : public Rejector {
 public:
  /// `target_size`: number of target elements the associator indexes into.
  explicit OneToOneRejector(std::size_t target_size);
  std::string name() const override { return "one_to_one"; }
  void reject(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& pairs) const override;

 private:
  mutable std::vector<std::uint64_t> best_;  // per target element: (distance bits << 32) | source index
};

/// Normal angle: drops pairs whose source normal (rotated by the estimate) and target normal differ by more than
/// `max_angle_deg`. Needs normals in both clouds of `problem` and an associator whose target elements are target
/// points (kd-tree or projective). Unoriented normals (PCA without a viewpoint) are compared up to sign when
/// `unoriented` is set.
class NormalAngleRejector final : public Rejector {
 public:
  NormalAngleRejector(const RegistrationProblem& problem, double max_angle_deg, bool unoriented = false);
  std::string name() const override { return "normal_angle"; }
  void reject(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& pairs) const override;

 private:
  const RegistrationProblem& problem_;
  double min_cos_;
  bool unoriented_;
};

/// Target view (the part of the scene both frames saw): drops pairs whose source point, at the estimate, lies
/// behind the target camera or projects outside its image. A surface only the source frame saw has no counterpart
/// in the target; its nearest neighbour lies on the target's outline, and such pairs pull the estimate toward the
/// overlap they do not belong to (Turk & Levoy 1994 drop pairs on a mesh's boundary for the same reason). After a
/// camera turn of 8 deg a tenth of the image is such a surface. The target cloud must be in the frame
/// `T_camera_target` maps into the camera whose image `intrinsics` describe.
class ViewRejector final : public Rejector {
 public:
  ViewRejector(const RegistrationProblem& problem, const Intrinsics& intrinsics,
               const Eigen::Isometry3d& T_camera_target);
  std::string name() const override { return "target_view"; }
  void reject(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& pairs) const override;

 private:
  const RegistrationProblem& problem_;
  Intrinsics intrinsics_;
  Eigen::Isometry3d T_camera_centred_;  // the target's centred frame into its camera
};

/// Trimmed (Chetverikov et al. 2002, trimmed ICP): keeps the `keep_fraction` (0, 1] of pairs with the smallest
/// distances.
class TrimmedRejector final : public Rejector {
 public:
  explicit TrimmedRejector(double keep_fraction);
  std::string name() const override { return "trimmed"; }
  void reject(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& pairs) const override;

 private:
  double keep_fraction_;
  mutable std::vector<float> scratch_;
};

}  // namespace recal
