#include "recal/sim/shapes.hpp"

#include <algorithm>
#include <cmath>

namespace recal::sim {
namespace {

// Roots of a t^2 + b t + c = 0 in ascending order, by the cancellation-free form (Press et al., Numerical
// Recipes, sec. 5.6). False when there are no real roots.
bool solve_quadratic(double a, double b, double c, double& t0, double& t1) {
  if (std::abs(a) < 1e-300) return false;
  const double discriminant = b * b - 4 * a * c;
  if (discriminant < 0) return false;
  const double q = -0.5 * (b + std::copysign(std::sqrt(discriminant), b));
  t0 = q / a;
  t1 = q != 0.0 ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  return true;
}

bool intersect_box(const Eigen::Vector3d& h, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                   double t_max, ShapeHit& hit) {
  // Slab method (Kay and Kajiya 1986).
  double near = -1e300, far = 1e300;
  int axis = 0;
  double sign = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-300) {
      if (std::abs(o[i]) > h[i]) return false;
      continue;
    }
    const double inv = 1.0 / d[i];
    double ta = (-h[i] - o[i]) * inv, tb = (h[i] - o[i]) * inv;
    double s = -1.0;
    if (ta > tb) {
      std::swap(ta, tb);
      s = 1.0;
    }
    if (ta > near) {
      near = ta;
      axis = i;
      sign = s;
    }
    far = std::min(far, tb);
    if (near > far) return false;
  }
  if (near <= t_min || near >= t_max) return false;
  hit.t = near;
  hit.normal = Eigen::Vector3d::Zero();
  hit.normal[axis] = sign;
  const Eigen::Vector3d p = o + near * d;
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;
  hit.s = p[a];
  hit.u = p[b];
  return true;
}

bool intersect_sphere_at(double radius, const Eigen::Vector3d& centre, const Eigen::Vector3d& o,
                         const Eigen::Vector3d& d, double t_min, double t_max, ShapeHit& hit) {
  const Eigen::Vector3d oc = o - centre;
  double t0, t1;
  if (!solve_quadratic(d.squaredNorm(), 2 * oc.dot(d), oc.squaredNorm() - radius * radius, t0, t1)) return false;
  const double t = t0 > t_min ? t0 : t1;
  if (t <= t_min || t >= t_max) return false;
  hit.t = t;
  const Eigen::Vector3d n = (oc + t * d) / radius;
  hit.normal = n;
  // Equirectangular coordinates scaled to metres on the surface.
  hit.s = radius * std::atan2(n.y(), n.x());
  hit.u = radius * std::asin(std::clamp(n.z(), -1.0, 1.0));
  return true;
}

// The side of a z-aligned cylinder of radius r, |z| <= half_height.
bool intersect_tube(double r, double half_height, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                    double t_max, ShapeHit& hit) {
  double t0, t1;
  if (!solve_quadratic(d.x() * d.x() + d.y() * d.y(), 2 * (o.x() * d.x() + o.y() * d.y()),
                       o.x() * o.x() + o.y() * o.y() - r * r, t0, t1)) {
    return false;
  }
  for (double t : {t0, t1}) {
    if (t <= t_min || t >= t_max) continue;
    const Eigen::Vector3d p = o + t * d;
    if (std::abs(p.z()) > half_height) continue;
    hit.t = t;
    hit.normal = Eigen::Vector3d(p.x() / r, p.y() / r, 0.0);
    hit.s = r * std::atan2(p.y(), p.x());
    hit.u = p.z();
    return true;
  }
  return false;
}

bool intersect_cylinder(double r, double half_height, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                        double t_min, double t_max, ShapeHit& hit) {
  bool found = intersect_tube(r, half_height, o, d, t_min, t_max, hit);
  if (std::abs(d.z()) > 1e-300) {
    for (double z : {-half_height, half_height}) {
      const double t = (z - o.z()) / d.z();
      if (t <= t_min || t >= (found ? hit.t : t_max)) continue;
      const Eigen::Vector3d p = o + t * d;
      if (p.x() * p.x() + p.y() * p.y() > r * r) continue;
      hit.t = t;
      hit.normal = Eigen::Vector3d(0, 0, z > 0 ? 1.0 : -1.0);
      hit.s = p.x();
      hit.u = p.y();
      found = true;
    }
  }
  return found;
}

bool intersect_capsule(double r, double half_height, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                       double t_min, double t_max, ShapeHit& hit) {
  bool found = intersect_tube(r, half_height, o, d, t_min, t_max, hit);
  for (double z : {-half_height, half_height}) {
    ShapeHit cap;
    if (intersect_sphere_at(r, Eigen::Vector3d(0, 0, z), o, d, t_min, found ? hit.t : t_max, cap)) {
      // Only the hemisphere beyond the straight part belongs to the capsule's surface.
      const double pz = o.z() + cap.t * d.z();
      if ((z > 0 && pz >= z) || (z < 0 && pz <= z) || half_height == 0.0) {
        hit = cap;
        hit.u += z;
        found = true;
      }
    }
  }
  return found;
}

}  // namespace

Shape Shape::box(const Eigen::Vector3d& half_extents) {
  Shape s;
  s.type = ShapeType::kBox;
  s.half_extents = half_extents;
  return s;
}
Shape Shape::cylinder(double radius, double half_height) {
  Shape s;
  s.type = ShapeType::kCylinder;
  s.radius = radius;
  s.half_height = half_height;
  return s;
}
Shape Shape::sphere(double radius) {
  Shape s;
  s.type = ShapeType::kSphere;
  s.radius = radius;
  return s;
}
Shape Shape::capsule(double radius, double half_height) {
  Shape s;
  s.type = ShapeType::kCapsule;
  s.radius = radius;
  s.half_height = half_height;
  return s;
}
Shape Shape::quad(double half_x, double half_y) {
  Shape s;
  s.type = ShapeType::kQuad;
  s.half_extents = Eigen::Vector3d(half_x, half_y, 0.0);
  return s;
}

Eigen::Vector3d Shape::local_bounds() const {
  switch (type) {
    case ShapeType::kBox: return half_extents;
    case ShapeType::kCylinder: return {radius, radius, half_height};
    case ShapeType::kSphere: return Eigen::Vector3d::Constant(radius);
    case ShapeType::kCapsule: return {radius, radius, half_height + radius};
    case ShapeType::kQuad: return {half_extents.x(), half_extents.y(), 0.0};
  }
  return half_extents;
}

bool intersect(const Shape& shape, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
               ShapeHit& hit) {
  switch (shape.type) {
    case ShapeType::kBox: return intersect_box(shape.half_extents, o, d, t_min, t_max, hit);
    case ShapeType::kCylinder: return intersect_cylinder(shape.radius, shape.half_height, o, d, t_min, t_max, hit);
    case ShapeType::kSphere: return intersect_sphere_at(shape.radius, Eigen::Vector3d::Zero(), o, d, t_min, t_max, hit);
    case ShapeType::kCapsule: return intersect_capsule(shape.radius, shape.half_height, o, d, t_min, t_max, hit);
    case ShapeType::kQuad: {
      if (std::abs(d.z()) < 1e-300) return false;
      const double t = -o.z() / d.z();
      if (t <= t_min || t >= t_max) return false;
      const Eigen::Vector3d p = o + t * d;
      if (std::abs(p.x()) > shape.half_extents.x() || std::abs(p.y()) > shape.half_extents.y()) return false;
      hit.t = t;
      hit.normal = Eigen::Vector3d::UnitZ();
      hit.s = p.x();
      hit.u = p.y();
      return true;
    }
  }
  return false;
}

}  // namespace recal::sim
