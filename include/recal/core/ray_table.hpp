#pragma once
// Per-pixel unit-depth rays, computed once per camera so that backprojection of every frame is two multiplies per
// pixel and the (iterative) undistortion never runs per frame. Tables of equal intrinsics share one immutable pair
// of arrays while any of them lives (a reference model's backprojector, its keypoint lifters, a recalibrator's and a
// monitor's pieces all ask for the same camera's): the undistortion runs once, and the arrays are held once.
// Thread-safety: immutable after construction; any number of threads may read one table, and tables may be built
// concurrently (the sharing is under a lock).

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "recal/core/intrinsics.hpp"

namespace recal {

class RayTable {
 public:
  RayTable();
  explicit RayTable(const Intrinsics& intrinsics);
  /// A table computed before (a saved reference model keeps its own): `x` and `y` row-major, width x height of
  /// `intrinsics`. Throws recal::Error (kBadInput) when their sizes disagree.
  RayTable(const Intrinsics& intrinsics, std::vector<float> x, std::vector<float> y);

  const Intrinsics& intrinsics() const { return intrinsics_; }
  int width() const { return intrinsics_.width; }
  int height() const { return intrinsics_.height; }

  /// x/z and y/z of the ray through the centre of pixel (u, v), row-major arrays of width*height.
  const std::vector<float>& x() const { return rays_->x; }
  const std::vector<float>& y() const { return rays_->y; }

  /// Ray (x/z, y/z, 1) through the pixel centre.
  Eigen::Vector3f ray(int u, int v) const {
    const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(width()) + static_cast<std::size_t>(u);
    return {rays_->x[i], rays_->y[i], 1.0f};
  }
  /// Ray through a sub-pixel position, bilinear between the four surrounding pixel centres (clamped at the border).
  Eigen::Vector3f ray_bilinear(double u, double v) const;

 private:
  Intrinsics intrinsics_;
  struct Rays {
    std::vector<float> x, y;
  };
  static std::shared_ptr<const Rays> compute(const Intrinsics& intrinsics);
  std::shared_ptr<const Rays> rays_;
};

}  // namespace recal
