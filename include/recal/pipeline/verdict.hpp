#pragma once
// The verdict stage of a recalibration: a pure function of the evidence the earlier stages gathered. It reads how
// the dense stage and the patch refinement ended, the depth comparison at the pose (depth_consistency.hpp), the
// pose's 95 % bounds counted on the agreeing patches, the bounds with each surface left out, the bench check and
// the second searches, and holds them against VerdictThresholds. Nothing here measures anything: the same evidence
// gives the same verdict, so each limit can be tested on its own (tests/pipeline/verdict_test.cpp).

#include <cstddef>
#include <string>

#include "recal/pipeline/recalibrator.hpp"

namespace recal {

/// What the verdict reads beyond the result's own fields.
struct VerdictContext {
  /// Valid current points that could land on what the registration used: the whole frame, or (bench moved) at
  /// most as many as the reference's workspace has pixels. The overlap is the compared points against these at
  /// the depth comparison's stride.
  std::size_t landable_points = 0;
  /// Keypoints, the user's guess or the frames' geometry estimated the motion before the dense stage. Without an
  /// estimate a dense stage that did not settle means the motion was out of its reach: `coarse_failed`, not
  /// `not_converged`.
  bool motion_estimated = true;
};

struct Verdict {
  bool accepted = false;
  RejectReason reason = RejectReason::kNone;
  std::string explanation;  ///< one sentence with the numbers behind the verdict
  /// Accepted, and the motion moves the workspace's centre and turns by less than the pose's own 95 % bounds: the
  /// frames cannot tell it from none, so the calibration stays as it is.
  bool unchanged = false;
};

/// The first limit `evidence` breaks, in the order that explains it best (a free direction, a registration that did
/// not settle, too little overlap, depth that disagrees, a bench that fits another pose, residuals beyond the noise,
/// bounds beyond the tolerance, a pose that hinges on one surface, a motion beyond the supported range, a rival
/// pose); accepted when none. The bounds are held against evidence.tolerance.
Verdict judge(const RecalibrationResult& evidence, const VerdictThresholds& limits, const VerdictContext& context);

}  // namespace recal
