#pragma once
// Exact ray intersection with the simulator's primitives, each in its own local frame.
//
// Rays are o + t d with d not necessarily unit: the renderer casts d = (x/z, y/z, 1) of a pixel in the camera
// frame, so t is the depth z of the hit directly. Intersections are computed in double precision in the shape's
// frame (a rigid transform keeps t). Only hits with t > t_min count (the first surface in front of the origin).
//
// Local frames: box centred, half extents along x y z; cylinder and capsule along z, centred, `half_height` the
// half length of the straight part; sphere centred; quad in the plane z = 0, half extents along x y, two-sided.

#include <Eigen/Core>

namespace recal::sim {

enum class ShapeType { kBox, kCylinder, kSphere, kCapsule, kQuad };

struct Shape {
  ShapeType type = ShapeType::kBox;
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.05);  ///< box; quad uses x, y [m]
  double radius = 0.05;       ///< cylinder, sphere, capsule [m]
  double half_height = 0.05;  ///< cylinder, capsule: half length along z of the straight part [m]

  static Shape box(const Eigen::Vector3d& half_extents);
  static Shape cylinder(double radius, double half_height);
  static Shape sphere(double radius);
  static Shape capsule(double radius, double half_height);
  static Shape quad(double half_x, double half_y);

  /// Half extents of the axis-aligned local bounding box.
  Eigen::Vector3d local_bounds() const;
};

/// Where a ray met a shape, in the shape's frame.
struct ShapeHit {
  double t = 0.0;                                        ///< ray parameter
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();     ///< outward unit normal (quad: +z)
  double s = 0.0, u = 0.0;                               ///< surface coordinates for texturing [m]
};

/// Nearest hit with t_min < t < t_max; false when there is none.
bool intersect(const Shape& shape, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min,
               double t_max, ShapeHit& hit);

}  // namespace recal::sim
