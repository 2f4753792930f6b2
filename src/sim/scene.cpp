#include "recal/sim/scene.hpp"

#include <algorithm>
#include <cmath>

namespace recal::sim {

std::vector<Part> Bench::parts() const {
  std::vector<Part> out;
  Part slab;
  slab.shape = Shape::box(Eigen::Vector3d(0.5 * length_m, 0.5 * depth_m, 0.5 * top_thickness_m));
  slab.T_object_part.translation() = Eigen::Vector3d(0, 0, -0.5 * top_thickness_m);
  slab.material = top;
  out.push_back(slab);
  if (legs) {
    const double leg_length = height_m - top_thickness_m;
    const double inset = 0.05 + 0.5 * leg_width_m;
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) {
        Part leg;
        leg.shape = Shape::box(Eigen::Vector3d(0.5 * leg_width_m, 0.5 * leg_width_m, 0.5 * leg_length));
        leg.T_object_part.translation() = Eigen::Vector3d(sx * (0.5 * length_m - inset), sy * (0.5 * depth_m - inset),
                                                          -top_thickness_m - 0.5 * leg_length);
        leg.material = frame;
        out.push_back(leg);
      }
    }
    // A stretcher between the back legs, as most workbenches have; it is what the camera sees of the frame below
    // the top besides the legs.
    Part rail;
    rail.shape = Shape::box(Eigen::Vector3d(0.5 * length_m - inset, 0.5 * leg_width_m * 0.6, 0.03));
    rail.T_object_part.translation() = Eigen::Vector3d(0, 0.5 * depth_m - inset, -height_m + 0.2);
    rail.material = frame;
    out.push_back(rail);
  }
  return out;
}

Eigen::Isometry3d Wall::T_room_wall() const {
  // Quad frame: z = the wall's normal (horizontal, at facing_rad), x = horizontal tangent, y = up.
  const Eigen::Vector3d normal(std::cos(facing_rad), std::sin(facing_rad), 0.0);
  const Eigen::Vector3d tangent(-std::sin(facing_rad), std::cos(facing_rad), 0.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = tangent;
  T.linear().col(1) = Eigen::Vector3d::UnitZ();
  T.linear().col(2) = normal;
  T.translation() = centre_m;
  return T;
}

AlignedBox Scene::workspace_world() const {
  double top = 0.05;
  for (const SceneObject& object : objects) {
    if (object.attached != Attachment::kBench) continue;
    for (const Part& part : object.parts) {
      const Eigen::Isometry3d T = object.T_parent_object * part.T_object_part;
      const Eigen::Vector3d half = T.linear().cwiseAbs() * part.shape.local_bounds();
      top = std::max(top, T.translation().z() + half.z() + 0.05);
    }
  }
  AlignedBox box;
  box.min = Eigen::Vector3d(-0.5 * bench.length_m - 0.02, -0.5 * bench.depth_m - 0.02, -0.05);
  box.max = Eigen::Vector3d(0.5 * bench.length_m + 0.02, 0.5 * bench.depth_m + 0.02, std::max(top, 0.1));
  return box;
}

std::optional<std::size_t> Scene::find_object(const std::string& object_name) const {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].name == object_name) return i;
  }
  return std::nullopt;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();  // looking straight down or up: keep image x along +x
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

}  // namespace recal::sim
