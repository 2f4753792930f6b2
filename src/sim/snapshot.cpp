#include "recal/sim/snapshot.hpp"

#include <string>

#include "recal/core/error.hpp"

namespace recal::sim {

SceneSnapshot snapshot(const Scene& scene, const SceneState& state) {
  if (!state.people.empty() && state.people.size() != scene.people.size()) {
    throw Error("scene state has " + std::to_string(state.people.size()) + " person poses for " +
                    std::to_string(scene.people.size()) + " people in scene '" + scene.name + "'",
                ErrorKind::kUsage);
  }
  SceneSnapshot out;
  auto add = [&](const Part& part, const Eigen::Isometry3d& T_room_object, SurfaceGroup group,
                 std::uint16_t object_id, std::uint16_t person_id) {
    PlacedPrimitive p;
    p.shape = part.shape;
    p.T_room_shape = T_room_object * part.T_object_part;
    p.material = part.material;
    p.group = group;
    p.object_id = object_id;
    p.person_id = person_id;
    out.primitives.push_back(p);
  };

  if (state.floor && scene.room.floor) {
    Part floor;
    floor.shape = Shape::quad(scene.room.floor_half_size_m, scene.room.floor_half_size_m);
    floor.T_object_part.translation() = Eigen::Vector3d(0, 0, -scene.bench.height_m);
    floor.material = scene.room.floor_material;
    add(floor, Eigen::Isometry3d::Identity(), SurfaceGroup::kRoom, 0, 0);
  }
  if (state.walls) {
    for (const Wall& wall : scene.room.walls) {
      Part quad;
      quad.shape = Shape::quad(0.5 * wall.width_m, 0.5 * wall.height_m);
      quad.T_object_part = wall.T_room_wall();
      quad.material = wall.material;
      add(quad, Eigen::Isometry3d::Identity(), SurfaceGroup::kRoom, 0, 0);
    }
  }
  const std::vector<Part> bench_parts = scene.bench.parts();
  for (std::size_t i = 0; i < bench_parts.size(); ++i) {
    if (i > 0 && !state.bench_frame) break;  // part 0 is the top
    add(bench_parts[i], state.T_room_bench, SurfaceGroup::kBench, 0, 0);
  }

  std::vector<Eigen::Isometry3d> T_parent_object(scene.objects.size());
  for (std::size_t i = 0; i < scene.objects.size(); ++i) T_parent_object[i] = scene.objects[i].T_parent_object;
  for (const auto& [index, pose] : state.moved_objects) {
    if (index >= scene.objects.size()) {
      throw Error("scene state moves object " + std::to_string(index) + " but scene '" + scene.name + "' has " +
                      std::to_string(scene.objects.size()),
                  ErrorKind::kUsage);
    }
    T_parent_object[index] = pose;
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& object = scene.objects[i];
    const bool on_bench = object.attached == Attachment::kBench;
    if (!on_bench && !state.room_objects) continue;
    const Eigen::Isometry3d T_room_object = (on_bench ? state.T_room_bench : Eigen::Isometry3d::Identity()) *
                                            T_parent_object[i];
    for (const Part& part : object.parts) {
      add(part, T_room_object, on_bench ? SurfaceGroup::kObject : SurfaceGroup::kRoom,
          static_cast<std::uint16_t>(i + 1), 0);
    }
  }
  for (std::size_t i = 0; i < state.people.size(); ++i) {
    for (const Part& part : person_parts(scene.people[i], state.people[i])) {
      add(part, Eigen::Isometry3d::Identity(), SurfaceGroup::kPerson, 0, static_cast<std::uint16_t>(i + 1));
    }
  }
  return out;
}

}  // namespace recal::sim
