#pragma once
// Simple articulated people: capsules for legs, torso and arms, spheres for head and hands, posed by a seeded
// reaching motion (leaning over the bench, hands on or above the table top) that changes from frame to frame.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "recal/sim/scene.hpp"

namespace recal::sim {

/// Joint positions in the room frame [m]. Index 0 is the person's left side, 1 the right.
struct PersonPose {
  Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
  Eigen::Vector3d neck = Eigen::Vector3d::Zero();
  Eigen::Vector3d head = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 2> hip{}, foot{}, shoulder{}, elbow{}, hand{};
};

/// Standing upright, arms hanging.
PersonPose rest_pose(const Person& person, double floor_z_m);

/// The pose of `person` in frame `frame`: a lean towards the bench, a small step sideways, each hand reaching for a
/// random point on or above the table top (or hanging at the side). Deterministic in (seed, person_index, frame).
/// `T_room_bench` places the bench whose top the hands reach for.
PersonPose pose_person(const Person& person, const Bench& bench, const Eigen::Isometry3d& T_room_bench,
                       std::uint64_t seed, int person_index, int frame);

/// The person's primitives for `pose`, with T_object_part in the room frame.
std::vector<Part> person_parts(const Person& person, const PersonPose& pose);

}  // namespace recal::sim
