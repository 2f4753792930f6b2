#pragma once
// The form in which the registration loop reads a cloud: centred, single precision, structure of arrays.
//
// Coordinates are stored relative to `centre` (a point of the cloud's own frame, [m]) so that float keeps
// sub-micrometre resolution however far the scene is from the origin, and so that rotations in the loop act about
// the data rather than about a distant origin. Positions and covariance entries are separate arrays (x[], y[], z[],
// cov[0][], ...), so that the per-point kernels stream through memory and vectorise; normals live only in the plane
// rows (nx ny nz d per element), the layout that kernels reading elements in random order want.
//
// A source cloud keeps only its usable points (compacted). A target cloud that is organized keeps its full pixel
// grid (element index == pixel index, so projective association can address it) with unusable pixels set to NaN;
// an unorganized target is compacted like a source. "Usable" means a finite position and finite values for every
// attribute that was requested.
//
// Thread-safety: immutable after construction; any number of threads may read it.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "recal/core/point_cloud.hpp"

namespace recal {

/// Which per-point attributes a residual model needs from a cloud.
struct CloudAttributes {
  bool normals = false;
  bool covariances = false;  ///< may be derived from normals when the cloud has none (see RegistrationCloud)
};

class RegistrationCloud {
 public:
  /// How a cloud is laid out for the loop.
  enum class Layout {
    kCompact,  ///< usable points only, in their original order
    kGrid,     ///< organized clouds only: every pixel, unusable ones NaN
  };

  RegistrationCloud() = default;
  /// Copies the usable points of `cloud` relative to `centre` ([m], in the cloud's frame). Covariances, when
  /// requested and absent from the cloud, are derived from its normals as Segal et al. 2009 (sec. III-B) regularise
  /// them: C = e n n^T + (I - n n^T) with e = `plane_epsilon` (a thin disc along the local plane). Throws
  /// recal::Error (naming `context`) when a requested attribute is missing entirely, or kGrid is asked of an
  /// unorganized cloud.
  RegistrationCloud(const PointCloud& cloud, const Eigen::Vector3d& centre, const CloudAttributes& attributes,
                    Layout layout, const std::string& context, float plane_epsilon = 1e-3f);

  std::size_t size() const { return x.size(); }
  bool empty() const { return x.empty(); }
  bool has_normals() const { return !planes.empty(); }
  bool has_covariances() const { return !cov[0].empty(); }
  bool grid() const { return height > 0; }
  /// Number of elements with a finite position.
  std::size_t count_usable() const { return usable_; }

  /// Element i as a double vector in centred coordinates.
  Eigen::Vector3d point(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Eigen::Vector3d normal(std::size_t i) const {
    const float* row = planes.data() + 4 * i;
    return {row[0], row[1], row[2]};
  }
  Eigen::Matrix3d covariance(std::size_t i) const;
  bool usable(std::size_t i) const { return x[i] == x[i]; }  // NaN marks a pixel without a usable point

  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< [m] in the cloud's frame
  std::vector<float> x, y, z;                        ///< [m], relative to centre
  /// Covariance entries xx, xy, xz, yy, yz, zz [m^2 or unitless after regularisation]; empty when not requested.
  std::array<std::vector<float>, 6> cov;
  /// With normals (empty otherwise): each element's unit normal and tangent plane as one 16-byte row (nx ny nz d)
  /// with d = n . p (centred), for kernels that read target elements in random order: one load instead of six
  /// scattered ones, and half the bytes of position + normal (point-to-plane needs only n . p - d). One extra all-zero row follows the last element
  /// (index size()): kernels point lanes without a pair at it instead of masking them.
  std::vector<float> planes;
  /// Compact layout: element -> index in the PointCloud it was built from. Empty for the grid layout, whose
  /// element i is pixel i.
  std::vector<std::uint32_t> source_index;
  std::size_t width = 0;                    ///< grid layout only: pixels per row
  std::size_t height = 0;                   ///< grid layout only: rows (0 for the compact layout)

 private:
  std::size_t usable_ = 0;
};

}  // namespace recal
