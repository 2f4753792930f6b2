#pragma once
// The correspondence search piece of the registration loop (step 1 of Besl & McKay's ICP): pair each source element
// with a target element at the current pose. Called once per iteration on the whole batch.
//
// An associator is built for one RegistrationProblem and keeps a reference to it (and whatever search structure it
// needs). `T` is always the centred pose (see registration_problem.hpp).
// Thread-safety: an associator belongs to one registration, as every piece of the loop (residual_model.hpp):
// associate() is const but may keep memory between calls (kd_tree_associator.hpp), so one associator object must
// never serve two registrations at once.

#include <Eigen/Geometry>
#include <string>

#include "recal/registration/engine/correspondences.hpp"

namespace recal {

class Associator {
 public:
  virtual ~Associator() = default;
  virtual std::string name() const = 0;
  /// Fills `out` (resized to the source size): target element and squared distance [m^2] per source element, or
  /// kNoMatch. Must give the same pairs for any `num_threads`.
  virtual void associate(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& out) const = 0;
};

}  // namespace recal
