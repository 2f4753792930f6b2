#pragma once
// Fast Point Feature Histograms (Rusu, Blodow & Beetz 2009, "Fast Point Feature Histograms (FPFH) for 3D
// Registration"): a 33-D descriptor of the surface shape around a point, invariant to rigid motion, used to match
// points between two clouds that have no initial alignment.
//
// For every pair (p, q) of a point and a neighbour within radius_m, the Darboux frame of the pair gives three angles
// (alpha, phi, theta, see PairFeature). The simplified point feature histogram SPFH(p) bins them over p's
// neighbours, 11 bins per angle. The descriptor adds the neighbours' SPFHs, weighted by inverse distance:
//   FPFH(p) = SPFH(p) + sum_k w_k SPFH(p_k) / sum_k w_k,   w_k = 1 / |p - p_k|.
// The paper writes the neighbour term as (1/k) sum_k w_k SPFH(p_k); dividing by sum w_k instead keeps its weight
// against SPFH(p) independent of the unit of length. Each 11-bin block is normalised to sum to 100, so descriptors
// do not depend on the number of neighbours.
//
// Normals must be oriented consistently between the clouds that are compared (e.g. all towards the camera):
// alpha and theta change sign with a normal.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "recal/core/point_cloud.hpp"

namespace recal {

constexpr int kFpfhBinsPerAngle = 11;
constexpr int kFpfhDims = 3 * kFpfhBinsPerAngle;

/// The Darboux-frame angles of an oriented point pair (Rusu et al. 2009, sec. III). The point whose normal makes the
/// smaller angle with the line towards the other becomes the source s; with d = (p_t - p_s) / |p_t - p_s|:
///   u = n_s,  v = (u x d) normalised,  w = u x v,
///   alpha = v . n_t,  phi = u . d,  theta = atan2(w . n_t, u . n_t).
/// The result does not depend on which point of the pair is passed first (except on an exact tie of the angles).
struct PairFeature {
  float alpha = 0;       ///< in [-1, 1]
  float phi = 0;         ///< in [-1, 1]
  float theta = 0;       ///< [rad], in [-pi, pi]
  float distance_m = 0;  ///< |p_t - p_s| [m] (not binned by FPFH)
};

/// False when the pair has no frame: coincident points, or a normal parallel to the line between the points.
/// Normals must be unit length.
bool pair_feature(const Eigen::Vector3f& p_a, const Eigen::Vector3f& n_a, const Eigen::Vector3f& p_b,
                  const Eigen::Vector3f& n_b, PairFeature& out);

struct FpfhOptions {
  float radius_m = 0.025f;  ///< neighbourhood of the SPFH pairs and of the FPFH weighting [m]
  int max_neighbors = 0;    ///< use only the closest this many within radius_m (0: all)
  int min_neighbors = 5;    ///< a point with fewer usable neighbours gets no descriptor
  int num_threads = 1;      ///< OpenMP threads; the descriptors do not depend on it
};

struct FpfhFeatures {
  /// kFpfhDims x size(): column i describes cloud point i; each 11-bin block (alpha, phi, theta) sums to 100.
  /// Columns of points without a descriptor are zero.
  Eigen::MatrixXf descriptors;
  std::vector<std::uint8_t> valid;  ///< 1 where column i holds a descriptor

  std::size_t size() const { return valid.size(); }
  std::size_t count_valid() const;
};

/// Descriptors for every point of `cloud` (organized or not). A point gets none when it is invalid, has a non-finite
/// position or normal, or has fewer than min_neighbors neighbours with a normal. Throws recal::Error when the cloud
/// has no normals (estimate_normals first), is inconsistent, or an option is out of range.
/// Thread-safety: reads `cloud` only; concurrent calls on the same cloud are safe.
FpfhFeatures compute_fpfh(const PointCloud& cloud, const FpfhOptions& options = {});

}  // namespace recal
