#pragma once
// A simulated work cell: a room (floor, walls), a workbench with objects on it, objects standing in the room,
// people at the bench, and the calibrated camera.
//
// Frames (docs/SIMULATOR.md):
//   bench  attached to the workbench: origin at the centre of the table top, x along the long side, y towards the
//          back of the bench (away from the operator), z up. This is recal's world frame: z = 0 at the table top,
//          the floor at z = -bench.height_m.
//   room   the building. It coincides with the world frame at calibration time; when the bench is pushed
//          (SceneState::T_room_bench != I), the world frame moves with the bench and the room stays.
//   object the base frame of an object: origin at the centre of its footprint on its support, z up.
// Units: metres, radians.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "recal/core/box.hpp"
#include "recal/sim/sensor_model.hpp"
#include "recal/sim/shapes.hpp"
#include "recal/sim/texture.hpp"

namespace recal::sim {

/// One primitive of an object, placed in the object's base frame.
struct Part {
  Shape shape;
  Eigen::Isometry3d T_object_part = Eigen::Isometry3d::Identity();
  Material material;
};

enum class Attachment { kBench, kRoom };

struct SceneObject {
  std::string name;
  std::string type;  ///< what the scene JSON called it: box, cylinder, bin, tray, pegboard, shelf, ...
  Attachment attached = Attachment::kBench;
  Eigen::Isometry3d T_parent_object = Eigen::Isometry3d::Identity();  ///< in the bench (or room) frame
  std::vector<Part> parts;
};

struct Bench {
  double length_m = 1.6;         ///< along x
  double depth_m = 0.8;          ///< along y
  double height_m = 0.9;         ///< floor to the top surface
  double top_thickness_m = 0.04;
  double leg_width_m = 0.06;
  bool legs = true;
  Material top;
  Material frame;

  /// Top and legs in the bench frame (top surface at z = 0).
  std::vector<Part> parts() const;
};

/// A vertical wall: a quad of width x height whose front faces `facing_rad` in the room's xy plane.
struct Wall {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  ///< room frame
  double facing_rad = 0.0;
  double width_m = 4.0;
  double height_m = 2.5;
  Material material;

  Eigen::Isometry3d T_room_wall() const;
};

struct Room {
  bool floor = true;
  Material floor_material;
  double floor_half_size_m = 4.0;  ///< the floor is a square of this half size centred below the bench
  std::vector<Wall> walls;
};

/// A person standing at the bench, posed per frame by pose_person() (recal/sim/person.hpp).
struct Person {
  std::string name;
  Eigen::Vector2d position_m = Eigen::Vector2d(0.0, -0.7);  ///< where they stand, room frame xy [m]
  double facing_rad = 1.5707963267948966;                    ///< direction they face (pi/2: towards +y)
  double height_m = 1.75;
  Material clothing;
  Material skin;
  Material hair;
};

struct Scene {
  std::string name;
  Room room;
  Bench bench;
  std::vector<SceneObject> objects;
  std::vector<Person> people;
  /// The calibrated camera pose (world = bench frame at calibration time).
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  /// The sensor model the cell is seen with (Kinect v2 defaults; a scene file may override fields).
  SensorModel sensor;

  /// The bench region in the world frame: the table top's footprint with a 2 cm margin, from 5 cm below the top
  /// to 5 cm above the highest bench-attached object. Used as the calibration's workspace_world.
  AlignedBox workspace_world() const;
  /// Index of the object called `name`, or nullopt.
  std::optional<std::size_t> find_object(const std::string& name) const;
};

/// Camera pose looking from `eye` at `target` (both in the same frame), with image x along the horizontal
/// direction that is right of the view and image y pointing down.
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

}  // namespace recal::sim
