#pragma once
// Small hand-made scenes for the simulator's tests: a camera at the room origin looking along +z, and primitives
// placed in front of it.

#include <Eigen/Geometry>

#include "recal/sim/snapshot.hpp"

namespace recal::sim::testing {

inline Material plain(double albedo) {
  Material m;
  m.pattern = Pattern::kPlain;
  m.albedo = albedo;
  return m;
}

/// A large quad through `centre` whose normal is `normal` (camera frame = room frame).
inline PlacedPrimitive plane(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double albedo = 0.8,
                             double half_size = 5.0) {
  PlacedPrimitive p;
  p.shape = Shape::quad(half_size, half_size);
  p.T_room_shape.linear() =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), normal.normalized()).toRotationMatrix();
  p.T_room_shape.translation() = centre;
  p.material = plain(albedo);
  p.group = SurfaceGroup::kRoom;
  return p;
}

inline PlacedPrimitive box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half, double albedo = 0.8) {
  PlacedPrimitive p;
  p.shape = Shape::box(half);
  p.T_room_shape = pose;
  p.material = plain(albedo);
  p.group = SurfaceGroup::kObject;
  p.object_id = 1;
  return p;
}

inline SceneSnapshot scene_of(std::initializer_list<PlacedPrimitive> primitives) {
  SceneSnapshot s;
  s.primitives.assign(primitives.begin(), primitives.end());
  return s;
}

}  // namespace recal::sim::testing
