#pragma once
// Nearest-neighbour association through a k-d tree over the target (Besl & McKay 1992, step 1), with a maximum
// distance and optional reciprocal (mutual) matching: a pair (i, j) is kept only when source element i is also the
// nearest source element to target element j (Holz et al. 2015, "reciprocal correspondences").

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "recal/registration/engine/associator.hpp"
#include "recal/registration/engine/registration_problem.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal {

struct KdTreeAssociationOptions {
  double max_distance_m = 0.05;  ///< pairs farther apart are not formed [m]; <= 0 or infinite: no limit
  bool mutual = false;           ///< keep only reciprocal nearest neighbours
};

/// Thread-safety: associate() runs its own threads but keeps per-element memory between calls (see below): one
/// associator belongs to one registration (associator.hpp) and must not be used by several callers at once.
///
/// Exact reuse of the previous search (a warm start that changes no pair): each element remembers the position it
/// was last searched from, its partner at distance d1 and the distance d2 of the runner-up there. When the element
/// has moved by delta since then, its partner is now at most d1 + delta away and every other target point at least
/// d2 - delta, so while d1 + delta < d2 - delta (with a margin far above float rounding) the partner is still the
/// nearest and no search is needed; the distance is recomputed at the new position. Near the optimum, where the
/// updates are micrometres, almost no element searches again. Finding the runner-up costs about half a search more,
/// so it is only done once the estimate moves by less than kRememberBelow_m between calls (a global, pose-only
/// decision: results never depend on it, nor on the thread count).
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
  struct Memory {
    float x = 0, y = 0, z = 0;        // centred query position of the last search [m]
    std::uint32_t target = kNoMatch;  // nearest target element found there; kNoMatch: search next time
    float d1 = 0, d2 = 0;             // distance to it and to the runner-up (or the gate) [m]
  };
  mutable std::vector<Memory> memory_;  // per source element
  mutable std::optional<Eigen::Isometry3d> last_T_;  // the pose of the previous call
  float source_radius_m_ = 0;                          // farthest usable source element from the centroid
};

}  // namespace recal
