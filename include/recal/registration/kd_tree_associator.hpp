#pragma once
// Nearest-neighbour association through a k-d tree over the target (Besl & McKay 1992, step 1), with a maximum
// distance and optional reciprocal (mutual) matching: a pair (i, j) is kept only when source element i is also the
// nearest source element to target element j (Holz et al. 2015, "reciprocal correspondences").

#include <memory>

#include "recal/registration/associator.hpp"
#include "recal/registration/registration_problem.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal {

struct KdTreeAssociationOptions {
  double max_distance_m = 0.05;  ///< pairs farther apart are not formed [m]; <= 0 or infinite: no limit
  bool mutual = false;           ///< keep only reciprocal nearest neighbours
};

class KdTreeAssociator final : public Associator {
 public:
  /// Builds a tree over the usable target elements (and over the source when mutual). Keeps a reference to
  /// `problem`, which must outlive the associator.
  KdTreeAssociator(const RegistrationProblem& problem, const KdTreeAssociationOptions& options);
  ~KdTreeAssociator() override;

  std::string name() const override { return options_.mutual ? "kd_tree_mutual" : "kd_tree"; }
  void associate(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& out) const override;

 private:
  const RegistrationProblem& problem_;
  KdTreeAssociationOptions options_;
  KdTree target_tree_;
  KdTree source_tree_;  // mutual only, in centred source coordinates
};

}  // namespace recal
