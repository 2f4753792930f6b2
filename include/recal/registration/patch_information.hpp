#pragma once
// How well a registration pins the pose, counted per independent surface patch rather than per pixel, and only
// from the surfaces that agree between the two frames.
//
// Counting every pixel pair as an independent measurement (sigma^2 H^-1 over the pairs) is wrong twice on real
// depth frames:
//   - neighbouring pixels share their errors (a time-of-flight camera's multipath and intensity bias, the
//     surface's own deviation from the fitted plane, the reference's median), so the spread of one pixel
//     overstates what thousands of them average to: on independent renders the true error was 0.7-14x the
//     reported sigma;
//   - per-pixel normals of a noisy plane point in random directions, and their in-plane parts lend a bare plane
//     information along the motions it cannot tell apart (about 2 % of the largest eigenvalue at 0.6 m), so a
//     relative threshold had to be set high enough to refuse that, which also refused benches whose length is
//     pinned only by a few object faces.
// Here the reference image is cut into square patches and each patch is one measurement:
//   plane      PCA of the patch's reference points (of the surface in front where the patch crosses a depth
//              edge, so that a table leg or a box's side seen before the floor still counts): centroid c, normal n
//              (smallest eigenvector), and the
//              covariance of n from the fit, Cov(n) = lambda_0 / m sum_{k=1,2} e_k e_k^T / lambda_k (the normal of
//              a least-squares plane through m points with in-plane spreads lambda_k and out-of-plane lambda_0),
//              scaled by how much more neighbouring patches of one surface actually differ (the sensor's noise is
//              not independent from pixel to pixel)
//   residual   the m' posed current points p' that land on the patch (reference camera frame), each against the
//              reference point q at its pixel, give r = mean n . (p' - q), with variance sigma^2 = s^2 / m' +
//              sigma_sys^2: the scatter of the differences (the noise of both frames; never taken below what the
//              sensor's noise model gives for a difference of two frames, sqrt(2) sigma_z at the patch's depth,
//              since a handful of samples can agree by chance and would otherwise weigh like thousands) and a
//              systematic part that a
//              patch's pixels share, the same for every patch, estimated so that the median of r^2 / sigma^2 is
//              that of a chi-square with one degree of freedom (robust to a minority of moved surfaces). Against
//              the points at the same pixels rather than the plane's centroid, a patch that is not exactly flat
//              gives no offset that depends on which of its pixels the current points happen to land on
//   agreement  a patch takes part when |r| <= k sigma and most of its compared points were consistent: a moved
//              object, a hand, a sleeve give patch means far beyond their own noise and are left out, so the
//              information comes only from surfaces that agree between the two frames
//   information H = sum w (J J^T - Cov(J)), w = 1 / sigma^2, J = [(p' x n)^T, n^T], Cov(J) = A Cov(n) A^T with
//              A = [[p']_x; I]: the errors-in-variables correction (Fuller 1987, "Measurement error models",
//              ch. 2) subtracts what the normals' noise alone adds on average (and three times the scatter of that
//              sum, sqrt(2 / patches) of it), so a bare plane keeps no information along its free directions; the
//              result is projected onto the positive semidefinite cone
//   step       the Gauss-Newton step xi = -H^+ sum w J r refines the pose on the agreeing patches alone, along
//              the directions they pin well
//   rivals     two poses compared on the same patches: the robust chi-square sum min(r^2 / sigma^2, k^2) over the
//              patches that agree at either (one measured at only one of them counts k^2 at the other), the
//              difference between the poses a log-likelihood ratio (times -2) of the two explanations
//   surfaces   the agreeing patches joined into surfaces: neighbours in the patch grid whose centroids are within
//              5 % of their range of each other and whose normals differ by less than 45 deg (a box's faces are
//              separate surfaces, a bench top is one, a curved body one or a few); the information each surface
//              contributes, so that a caller can ask whether the pose hinges on any one of them (a person who
//              swayed, an object that was moved along the one direction only it pins)
//
// Frames and units: points in the reference camera frame [m]; xi = [w; v] perturbs T_reference_current on the left,
// T <- exp(xi) T, about the reference camera's origin (rotation [rad], translation [m]), as RegistrationResult's
// covariance. Thread-safety: pure functions.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "recal/core/depth_noise.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/core/pose.hpp"

namespace recal {

struct PatchOptions {
  int patch_px = 8;                    ///< patch edge in reference pixels
  double min_valid_fraction = 0.6;     ///< of a patch's pixels that must have a reference point
  /// A patch across a depth edge that is no plane as a whole: the surface in front of the edge is its plane when it
  /// covers at least this share of the patch (a table leg, a box's side before the wall).
  double min_front_fraction = 0.25;
  /// A patch is a plane when its points' RMS distance from the fitted plane is at most this many depth-noise
  /// sigmas at its depth (edges, corners and clutter are not; they still count in the registration itself).
  double max_plane_rms_sigmas = 2.5;
  double min_plane_rms_floor_m = 0.001;  ///< the planarity limit is never below this [m]
  std::size_t min_samples = 6;         ///< posed current points a patch needs
  double min_consistent_fraction = 0.8;  ///< of a patch's compared current points that must be consistent
  double agreement_sigmas = 3.0;       ///< k in |r| <= k sigma
};

/// One patch of the reference image, fitted once.
struct PatchPlane {
  bool planar = false;                 ///< enough valid points on a plane; the other fields are set only then
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();    ///< unit, towards the camera
  Eigen::Matrix3d normal_covariance = Eigen::Matrix3d::Zero();
  double difference_variance_m2 = 0;  ///< 2 sigma_z^2 at the patch's depth: the floor of a difference's scatter
};

/// The reference cloud's patches, fitted once and shared by every registration against it.
struct ReferencePatches {
  int patch_px = 8;
  int patches_x = 0, patches_y = 0;
  int width = 0;                       ///< of the reference image [px]
  /// How much more the normals scatter than independent noise explains, measured between neighbouring patches of
  /// one surface (at least 1); every patch's normal_covariance includes it.
  double normal_noise_scale = 1.0;
  std::vector<PatchPlane> planes;      ///< row-major, patches_y x patches_x
  /// Per reference pixel: the index of the patch whose plane it belongs to, or -1 (every valid pixel of a flat
  /// patch; only the front surface's of a patch across a depth edge; none of a patch that is no plane).
  std::vector<std::int32_t> plane_of_pixel;
};

/// Fits the patches of an organized reference cloud; `noise` gives the planarity limit per depth. Throws
/// recal::Error (kUsage) for an unorganized cloud or a patch size below 2.
ReferencePatches fit_reference_patches(const PointCloud& organized, const DepthNoiseModel& noise,
                                       const PatchOptions& options = {});

/// A current point after posing, where it landed in the reference image.
struct PosedSample {
  std::uint32_t pixel = 0;           ///< reference pixel index (row-major)
  bool consistent = false;           ///< the per-pixel comparison found it on the reference surface
  Eigen::Vector3f point = Eigen::Vector3f::Zero();  ///< posed current point, reference camera frame [m]
  Eigen::Vector3f reference_point = Eigen::Vector3f::Zero();  ///< the reference point at `pixel` [m]
};

struct PatchAnalysis {
  std::size_t planar_patches = 0;    ///< planar patches that received enough current points
  std::size_t agreeing_patches = 0;  ///< of those, the ones that took part
  double systematic_sigma_m = 0;     ///< sigma_sys [m]
  Matrix6d information = Matrix6d::Zero();  ///< H, corrected and positive semidefinite
  Vector6d gradient = Vector6d::Zero();     ///< sum w J r at the pose analysed
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< mean of the agreeing patches' centroids [m]
  std::vector<std::uint8_t> agreeing;  ///< per patch: 1 when it took part
  /// Per patch: its mean point-to-plane difference r [m] and the variance sigma^2 of r [m^2] (0: not measured).
  std::vector<float> residual_m, variance_m2;
  /// Per surface (see the header): its share of `information` (uncorrected for the projection onto the cone) and
  /// the mean centroid of its patches [m].
  std::vector<Matrix6d> surface_information;
  std::vector<Eigen::Vector3d> surface_centroid;

  /// The Gauss-Newton step xi = -H^+ g, taken only along the directions pinned to a standard deviation of at most
  /// `max_sigma_m` (rotation measured as displacement at the agreeing patches' distance from the camera): along a
  /// weakly pinned direction the patches' few measurements say less than the registration's every pixel, and a
  /// step there would move the pose by their noise.
  Vector6d step(double max_sigma_m) const;
};

/// Analyses the samples of one posed current frame against the reference patches.
PatchAnalysis analyse_patches(const ReferencePatches& patches, const std::vector<PosedSample>& samples,
                              const PatchOptions& options = {});

/// How much worse pose B explains the surfaces than pose A (see "rivals" above; both analyses of one reference's
/// patches): chi2(B) - chi2(A) over the patches agreeing at either, each patch's sigma^2 the larger of the two,
/// each term capped at `agreement_sigmas`^2. Under A's Gaussian model, a B within A's 99 % confidence region of
/// the 6 pose parameters gives at most 16.8 (chi-square, 6 degrees of freedom); a second minimum that explains the
/// surfaces as well as A gives about 0 or less.
double chi_square_increase(const PatchAnalysis& a, const PatchAnalysis& b, double agreement_sigmas);

/// How far the pose may be off, from an information matrix H (the covariance is H^-1; a direction with no
/// information has no bound, reported as kUnbounded).
struct PoseUncertainty {
  static constexpr double kUnbounded = 1e6;  ///< sigma of a direction nothing constrains [m or rad]
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< where translation is measured, reference camera frame [m]
  double translation_sigma_m = 0;       ///< sqrt of the largest eigenvalue of the point's displacement covariance
  Eigen::Vector3d weakest_translation = Eigen::Vector3d::UnitX();  ///< its direction (unit)
  double rotation_sigma_rad = 0;        ///< same for the rotation block
  Eigen::Vector3d weakest_rotation_axis = Eigen::Vector3d::UnitZ();
  Matrix6d covariance = Matrix6d::Zero();  ///< of xi about the reference camera's origin (kUnbounded^2 where free)
};

/// The covariance H^-1 of xi and the displacement of `point` under it (delta = v + w x point), in the frame of H.
/// `length_scale_m` sets how rotation and translation are compared when deciding that a direction has no
/// information (eigenvalues below 1e-12 of the largest in the scale-normalised space).
PoseUncertainty pose_uncertainty(const Matrix6d& information, const Eigen::Vector3d& point, double length_scale_m);

}  // namespace recal
