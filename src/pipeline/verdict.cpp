#include "recal/pipeline/verdict.hpp"

#include <algorithm>
#include <optional>
#include <sstream>

namespace recal {

namespace {

std::string format(double value, int precision) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(precision);
  s << value;
  return s.str();
}

// "(0.99, 0.05, 0.00)": a unit direction for messages.
std::string format_direction(const Eigen::Vector3d& v) {
  Eigen::Index largest = 0;
  v.cwiseAbs().maxCoeff(&largest);
  const Eigen::Vector3d u = v(largest) < 0 ? Eigen::Vector3d(-v) : v;  // an axis's sign is arbitrary
  return "(" + format(u.x() + 0.0, 2) + ", " + format(u.y() + 0.0, 2) + ", " + format(u.z() + 0.0, 2) +
         ") (world axes)";
}

// A bound for messages; a direction nothing pins has none.
std::string format_bound(double value, const char* unit) {
  return !(value < 1e5) ? std::string("infinity") : format(value, 3) + " " + unit;
}

// The evidence and what every limit derives from it.
struct Case {
  const RecalibrationResult& r;
  const VerdictThresholds& limits;
  const VerdictContext& context;
  double t_ratio;     // translation bound / tolerance
  double r_ratio;     // rotation bound / tolerance
  bool depth_agrees;  // the depth and the tiles pass their agreement limits
};

Verdict refuse(RejectReason reason, std::string explanation) { return {false, reason, std::move(explanation), false}; }

// Converged, or out of iterations (then the patch refinement decides whether it settled).
bool settled(RegistrationStatus status) {
  return status == RegistrationStatus::kConverged || status == RegistrationStatus::kMaxIterations;
}

// `uncertain`, or `degenerate` beyond unconstrained_factor tolerances: the weaker of translation and rotation,
// relative to the tolerance, named with its direction.
Verdict refuse_uncertain(const Case& c) {
  const RecalibrationResult& r = c.r;
  const bool translation = c.t_ratio >= c.r_ratio;
  const std::string what =
      translation ? "translation along " + format_direction(r.weakest_translation_world) + " only to +-" +
                        format_bound(1e3 * r.translation_bound_m, "mm") + " (95 %), the tolerance is " +
                        format(1e3 * r.tolerance.translation_m, 2) + " mm"
                  : "rotation about " + format_direction(r.weakest_rotation_axis_world) + " only to +-" +
                        format_bound(r.rotation_bound_deg, "deg") + " (95 %), the tolerance is " +
                        format(r.tolerance.rotation_deg, 3) + " deg";
  const bool unconstrained = std::max(c.t_ratio, c.r_ratio) > c.limits.unconstrained_factor;
  return refuse(unconstrained ? RejectReason::kDegenerate : RejectReason::kUncertain,
                "the surfaces that agree with the reference (" + std::to_string(r.agreeing_patches) +
                    " patches) pin the " + what);
}

// The depth agrees and yet a direction is free: the scene cannot tell, whether or not the registration settled
// (it may well have slid along the free direction until its budget ran out).
std::optional<Verdict> free_direction(const Case& c) {
  if (!c.depth_agrees || std::max(c.t_ratio, c.r_ratio) <= c.limits.unconstrained_factor) return std::nullopt;
  return refuse_uncertain(c);
}

// A dense stage that ran out of iterations near the optimum is finished by the patch refinement: the pose is
// converged when that refinement's last step was small against the pose's own uncertainty.
std::optional<Verdict> not_settled(const Case& c) {
  const RegistrationResult& fine = c.r.fine;
  if (settled(fine.status) && c.r.refinement_converged) return std::nullopt;
  return refuse(c.context.motion_estimated ? RejectReason::kNotConverged : RejectReason::kCoarseFailed,
                "the dense registration ended with status " + to_string(fine.status) + " (" +
                    to_string(fine.criterion) + ") starting from " + to_string(c.r.coarse_source) +
                    (settled(fine.status) ? ", and refining it on the agreeing surfaces did not settle" : ""));
}

std::optional<Verdict> low_overlap(const Case& c) {
  const ConsistencyCounts& counts = c.r.consistency;
  const std::size_t at_stride = std::max<std::size_t>(1, c.context.landable_points / 4);
  const double overlap = static_cast<double>(counts.compared) / static_cast<double>(at_stride);
  if (counts.compared >= c.limits.min_compared_points && overlap >= c.limits.min_overlap_fraction) return std::nullopt;
  return refuse(RejectReason::kLowOverlap, "only " + std::to_string(counts.compared) + " current points (" +
                                               format(100 * overlap, 1) + "%) land on the reference");
}

std::optional<Verdict> disagreement(const Case& c) {
  if (c.depth_agrees) return std::nullopt;
  const ConsistencyCounts& counts = c.r.consistency;
  return refuse(RejectReason::kDisagreement,
                format(100 * counts.agreement(), 1) + "% of the comparable depth and " +
                    format(100 * counts.tile_agreement(), 0) + "% of the image tiles agree with the reference (" +
                    std::to_string(counts.near_miss) + " near misses); at least " +
                    format(100 * c.limits.min_agreement, 0) + "% and " + format(100 * c.limits.min_tile_agreement, 0) +
                    "% are needed");
}

// The world is the bench: where the bench alone fits another pose clearly better, the pose is the room's, and the
// bench moved (shifted in its own plane, only its edges and what stands on it show it, and the whole frame's count
// takes those for moved objects).
std::optional<Verdict> bench_fits_another_pose(const Case& c) {
  const RecalibrationResult& r = c.r;
  if (r.bench_chi_square_increase <= c.limits.rival_chi_square_increase) return std::nullopt;
  return refuse(RejectReason::kDisagreement,
                "the bench alone fits a pose " + format(1e3 * r.bench_distance_m, 1) + " mm and " +
                    format(r.bench_distance_deg, 2) + " deg away better (chi-square " +
                    format(r.bench_chi_square_increase, 1) +
                    " lower) than the whole frame's: the bench may have moved rather than the camera");
}

std::optional<Verdict> high_residual(const Case& c) {
  const RecalibrationResult& r = c.r;
  if (r.fine.inlier_rmse_m <= c.limits.max_rmse_noise_ratio * r.expected_noise_m) return std::nullopt;
  return refuse(RejectReason::kHighResidual,
                "inlier RMSE " + format(1e3 * r.fine.inlier_rmse_m, 2) + " mm exceeds " +
                    format(c.limits.max_rmse_noise_ratio, 1) + " x the expected noise " +
                    format(1e3 * r.expected_noise_m, 2) + " mm (the current depth measures " +
                    format(r.measured_noise_scale, 1) + " x the calibration's noise model)");
}

std::optional<Verdict> beyond_tolerance(const Case& c) {
  if (c.t_ratio <= 1 && c.r_ratio <= 1) return std::nullopt;
  return refuse_uncertain(c);
}

std::optional<Verdict> hinges_on_one_surface(const Case& c) {
  const RecalibrationResult& r = c.r;
  const double hinge_t = r.without_one_surface_bound_m / r.tolerance.translation_m;
  const double hinge_r = r.without_one_surface_bound_deg / r.tolerance.rotation_deg;
  if (std::max(hinge_t, hinge_r) <= c.limits.single_surface_factor) return std::nullopt;
  const Eigen::Vector3d& at = r.hinge_surface_world;
  return refuse(RejectReason::kDegenerate,
                "the pose hinges on one surface (around (" + format(at.x(), 2) + ", " + format(at.y(), 2) + ", " +
                    format(at.z(), 2) + ") m in the world): without it the " +
                    (hinge_t >= hinge_r
                         ? "translation is pinned only to +-" + format_bound(1e3 * r.without_one_surface_bound_m, "mm")
                         : "rotation is pinned only to +-" + format_bound(r.without_one_surface_bound_deg, "deg")) +
                    " (95 %), more than " + format(c.limits.single_surface_factor, 0) + " x the tolerance");
}

std::optional<Verdict> motion_too_large(const Case& c) {
  const RecalibrationResult& r = c.r;
  if (r.translation_change_m <= c.limits.max_translation_m && r.rotation_change_deg <= c.limits.max_rotation_deg) {
    return std::nullopt;
  }
  return refuse(RejectReason::kMotionTooLarge, "the estimated motion " + format(r.translation_change_m, 3) + " m / " +
                                                   format(r.rotation_change_deg, 2) +
                                                   " deg is beyond the supported range");
}

// The second search is not refined on the patches: it is another pose only beyond twice the tolerance.
std::optional<Verdict> rival_pose(const Case& c) {
  const RecalibrationResult& r = c.r;
  const bool elsewhere = r.second_search_distance_m > 2 * r.tolerance.translation_m ||
                         r.second_search_distance_deg > 2 * r.tolerance.rotation_deg;
  if (!r.second_search || !r.second_search_agrees || !elsewhere ||
      r.second_search_consistent_share < c.limits.rival_consistent_share) {
    return std::nullopt;
  }
  return refuse(RejectReason::kAmbiguous,
                "no keypoints estimated the motion, and a second search (from the same start or restarted off the "
                "pose) ended " +
                    format(1e3 * r.second_search_distance_m, 1) + " mm and " +
                    format(r.second_search_distance_deg, 2) + " deg away where " +
                    format(100 * r.second_search_consistent_share, 0) +
                    "% as much of the depth agrees and the surfaces fit it about as well (chi-square " +
                    format(r.second_search_chi_square_increase, 1) + " against the pose's): two poses explain the frames");
}

Verdict accept(const Case& c) {
  const RecalibrationResult& r = c.r;
  // A motion within the pose's own 95 % bound is not one the frames can tell from none: the calibration stays as
  // it is rather than taking on the noise of this estimate (a monitor's false start, an unmoved cell).
  const Eigen::Vector3d& at = r.uncertainty.point;
  const bool unchanged = (r.T_reference_current * at - at).norm() <= r.translation_bound_m &&
                         r.rotation_change_deg <= r.rotation_bound_deg;
  const ConsistencyCounts& counts = r.consistency;
  return {true, RejectReason::kNone,
          (unchanged ? "no motion beyond the pose's own uncertainty, the calibration stays: " : "") +
              format(100 * counts.agreement(), 1) + "% of the depth and " + format(100 * counts.tile_agreement(), 0) +
              "% of the tiles agree, inlier RMSE " + format(1e3 * r.fine.inlier_rmse_m, 2) + " mm, pose within +-" +
              format(1e3 * r.translation_bound_m, 3) + " mm / +-" + format(r.rotation_bound_deg, 4) +
              " deg at the workspace (95 %)",
          unchanged};
}

using Limit = std::optional<Verdict> (*)(const Case&);

// The order that explains a refusal best: what the scene cannot tell at all first (more searching would not help),
// then whether the registration finished, then whether the frames agree at its pose, then how well it is pinned.
constexpr Limit kLimits[] = {free_direction, not_settled,      low_overlap,           disagreement,     bench_fits_another_pose,
                             high_residual,  beyond_tolerance, hinges_on_one_surface, motion_too_large, rival_pose};

}  // namespace

Verdict judge(const RecalibrationResult& evidence, const VerdictThresholds& limits, const VerdictContext& context) {
  const ConsistencyCounts& counts = evidence.consistency;
  const Case c{evidence,
               limits,
               context,
               evidence.translation_bound_m / evidence.tolerance.translation_m,
               evidence.rotation_bound_deg / evidence.tolerance.rotation_deg,
               counts.agreement() >= limits.min_agreement && counts.tile_agreement() >= limits.min_tile_agreement};
  for (const Limit limit : kLimits) {
    if (std::optional<Verdict> refused = limit(c)) return *refused;
  }
  return accept(c);
}

}  // namespace recal
