#pragma once
// The state of a work cell at one instant (where the bench is, how people stand, which objects were moved) and
// the flat list of placed primitives the renderer casts rays against.

#include <Eigen/Geometry>
#include <cstdint>
#include <utility>
#include <vector>

#include "recal/sim/person.hpp"
#include "recal/sim/scene.hpp"

namespace recal::sim {

/// What a surface belongs to; the renderer can report it per pixel.
enum class SurfaceGroup : std::uint8_t {
  kNone = 0,    ///< no surface (the ray left the scene)
  kRoom = 1,    ///< floor, walls, objects standing in the room
  kBench = 2,   ///< the workbench's top and frame
  kObject = 3,  ///< objects on the bench
  kPerson = 4,
};

struct SceneState {
  Eigen::Isometry3d T_room_bench = Eigen::Isometry3d::Identity();  ///< the bench in the room (I: as calibrated)
  std::vector<PersonPose> people;  ///< one per Scene::people to show them, empty to leave people out
  /// Objects knocked out of place: (index into Scene::objects, new T_parent_object).
  std::vector<std::pair<std::size_t, Eigen::Isometry3d>> moved_objects;
  bool floor = true;
  bool walls = true;
  bool room_objects = true;  ///< objects attached to the room
  bool bench_frame = true;   ///< legs and rails of the bench (the top is always there)
};

struct PlacedPrimitive {
  Shape shape;
  Eigen::Isometry3d T_room_shape = Eigen::Isometry3d::Identity();
  Material material;
  SurfaceGroup group = SurfaceGroup::kNone;
  std::uint16_t object_id = 0;  ///< 1 + index into Scene::objects; 0 for bench, room and people
  std::uint16_t person_id = 0;  ///< 1 + index into Scene::people; 0 otherwise
};

struct SceneSnapshot {
  std::vector<PlacedPrimitive> primitives;
};

/// Flattens `scene` in `state` into room-frame primitives. Throws recal::Error for a state that does not fit the
/// scene (people count, object index).
SceneSnapshot snapshot(const Scene& scene, const SceneState& state);

}  // namespace recal::sim
