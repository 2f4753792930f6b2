#pragma once
// Does a posed current frame agree with the reference? The independent check behind the verdict, the automatic
// mode choice and the bump monitor.
//
// Each current point p (current camera frame) is mapped into the reference camera, p' = T_reference_current p,
// projected into the reference image, and compared with the reference point q and normal n at that pixel:
//   consistent   |n . (p' - q)| <= tau(z)         the same surface, within the sensor noise
//   near miss    tau(z) < |p' - q| <= gross(z)    almost the same surface: what a wrong pose produces everywhere,
//                                                 and a moved object or a hand on the bench produces locally
//   unrelated    farther apart than gross(z)      a different surface: a person in front in either frame, the
//                                                 floor seen where the bench was, parallax - not evidence either way
// with tau(z) = noise_factor x sigma_z(z) + margin_m (sigma_z: the sensor's axial noise, core/depth_noise.hpp) and
// gross(z) = max(gross_min_m, gross_factor x tau(z)). The agreement of a pose is consistent / (consistent + near
// misses); a pose that is off by more than the noise turns most of the scene into near misses (or, far off, makes
// it unrelated, which `consistent_fraction` catches). Counts are also kept per tile of the reference image, so a
// pose must explain most of the image, not one large plane.
//
// Frames: current points in the current camera frame, reference cloud in the reference camera frame [m].
// Thread-safety: pure functions.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "recal/core/depth_noise.hpp"
#include "recal/core/intrinsics.hpp"
#include "recal/core/point_cloud.hpp"
#include "recal/registration/patch_information.hpp"

namespace recal {

struct ConsistencyOptions {
  DepthNoiseModel noise;      ///< the sensor's (the pipeline sets it from the calibration)
  double noise_factor = 3.0;  ///< tau = noise_factor x sigma_z(z) + margin_m
  double margin_m = 0.002;    ///< [m] quantisation and calibration slack
  double gross_factor = 8.0;  ///< gross = max(gross_min_m, gross_factor x tau)
  double gross_min_m = 0.05;  ///< [m]
  int stride = 1;             ///< compare every stride-th current pixel in each direction (organized clouds)
  /// Reference pixels with mask 0 are skipped (e.g. outside the workspace); nullptr: all.
  const std::vector<std::uint8_t>* reference_mask = nullptr;
  bool invert_mask = false;   ///< true: compare only where the mask is 0 (e.g. the room outside the workspace)
  int tile_size_px = 64;      ///< tiles of the reference image for the per-tile agreement
  std::size_t min_tile_points = 20;  ///< tiles with fewer judged (consistent + near miss) points are skipped
  double tile_agreement = 0.85;      ///< a tile agrees when its agreement reaches this
  /// When set, receives every point judged consistent or a near miss, posed into the reference camera, with its
  /// reference pixel and point (the verdict counts the pose's information per patch from them,
  /// registration/patch_information.hpp). Cleared first; the counts do not depend on it.
  std::vector<PosedSample>* samples = nullptr;
};

enum class DepthRelation { kConsistent, kNearMiss, kUnrelated };

/// How a posed point relates to the reference surface (the three relations above) for one set of options, in
/// single precision: the per-pixel test of the verdict, the mode choice and the monitor (tens of thousands of
/// pixels per frame).
class DepthClassifier {
 public:
  /// fx: the reference camera's focal length [px], for the footprint of a pixel at depth z (z / fx).
  DepthClassifier(const ConsistencyOptions& options, double fx);

  /// tau(z) [m] at reference depth z_m.
  float tau_m(float z_m) const {
    float tau = 0, gross = 0;
    thresholds(z_m, tau, gross);
    return tau;
  }
  float gross_m(float z_m) const {
    float tau = 0, gross = 0;
    thresholds(z_m, tau, gross);
    return gross;
  }

  /// How point p (already in the reference camera frame) relates to reference point q with normal n;
  /// plane_distance_m = n . (p - q).
  DepthRelation classify(const Eigen::Vector3f& p, const Eigen::Vector3f& q, const Eigen::Vector3f& n,
                         float& plane_distance_m) const {
    bool consistent = false, near_miss = false;
    classify_lanes(p.x() - q.x(), p.y() - q.y(), p.z() - q.z(), n.x(), n.y(), n.z(), q.z(), plane_distance_m,
                   consistent, near_miss);
    return consistent ? DepthRelation::kConsistent : near_miss ? DepthRelation::kNearMiss : DepthRelation::kUnrelated;
  }

  /// classify() on the coordinates of d = p - q, n and q.z, for one point (T = float) or for lanes of points (T a
  /// GCC/Clang vector of floats, the depth comparison's loop). consistent and near_miss are what comparing two T
  /// gives (bool, or lanes of -1 where true and 0) and exclude each other; neither: unrelated (where NaN ends).
  template <class T, class Mask = decltype(T{} < T{})>
  void classify_lanes(const T& dx, const T& dy, const T& dz, const T& nx, const T& ny, const T& nz, const T& qz,
                      T& plane_distance_m, Mask& consistent, Mask& near_miss) const {
    // Sums in Eigen's order for a 3-vector (x + (y + z)): the same bits as d.squaredNorm() and n.dot(d).
    const T distance_sq = dx * dx + (dy * dy + dz * dz);
    plane_distance_m = nx * dx + (ny * dy + nz * dz);
    T tau, gross;
    thresholds(qz, tau, gross);
    // A point may slide along the surface by about a pixel footprint (z / f) and still be the same surface; far
    // beyond that, a small plane distance only means the two points share a plane, not a place.
    const T reach = tau + 4.0f * qz * inverse_fx_;
    consistent = (plane_distance_m <= tau) & (-plane_distance_m <= tau) & (distance_sq <= reach * reach);
    near_miss = (!consistent) & (distance_sq <= gross * gross);
  }

 private:
  /// tau(z) and gross(z) [m] at reference depth z_m, for a float or for lanes of them.
  template <class T>
  void thresholds(const T& z_m, T& tau, T& gross) const {
    const T sigma_mm = a_mm_ + z_m * (b_mm_per_m_ + c_mm_per_m2_ * z_m), floor_mm = T{} + 0.1f;
    tau = noise_factor_ * (sigma_mm > floor_mm ? sigma_mm : floor_mm) * 1e-3f + margin_m_;
    const T scaled = gross_factor_ * tau, floor_m = T{} + gross_min_m_;
    gross = scaled > floor_m ? scaled : floor_m;
  }

  float a_mm_, b_mm_per_m_, c_mm_per_m2_;  ///< the noise model's sigma_z(z) = a + b z + c z^2 [mm]
  float noise_factor_, margin_m_, gross_factor_, gross_min_m_, inverse_fx_;
};

struct ConsistencyCounts {
  std::size_t compared = 0;    ///< current points that landed on a usable reference pixel
  std::size_t consistent = 0;
  std::size_t near_miss = 0;
  std::size_t unrelated = 0;
  std::size_t outside = 0;     ///< current points that left the reference image or hit an invalid/masked pixel
  double sum_sq_residual_m2 = 0;  ///< over the consistent points [m^2]
  std::size_t tiles_judged = 0;   ///< tiles with at least min_tile_points
  std::size_t tiles_agreeing = 0; ///< of those, tiles whose agreement reached tile_agreement

  /// consistent / (consistent + near_miss): the agreement of the pose. 0 when nothing was judged.
  double agreement() const {
    const std::size_t n = consistent + near_miss;
    return n == 0 ? 0.0 : static_cast<double>(consistent) / static_cast<double>(n);
  }
  /// consistent / compared: how much of what overlaps is the same surface (occluders lower it too).
  double consistent_fraction() const {
    return compared == 0 ? 0.0 : static_cast<double>(consistent) / static_cast<double>(compared);
  }
  /// tiles_agreeing / tiles_judged. 0 with no tile judged.
  double tile_agreement() const {
    return tiles_judged == 0 ? 0.0 : static_cast<double>(tiles_agreeing) / static_cast<double>(tiles_judged);
  }
  /// RMS point-to-plane residual of the consistent points [m].
  double consistent_rmse_m() const;
};

ConsistencyCounts compare_with_reference(const PointCloud& current, const Eigen::Isometry3d& T_reference_current,
                                         const PointCloud& reference, const Intrinsics& reference_camera,
                                         const ConsistencyOptions& options = {});

}  // namespace recal
