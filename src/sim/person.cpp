#include "recal/sim/person.hpp"

#include <algorithm>
#include <cmath>

#include "recal/sim/random.hpp"

namespace recal::sim {
namespace {

// Segment proportions of the body height (anthropometric ratios after Drillis and Contini 1966).
constexpr double kHipHeight = 0.53;
constexpr double kNeckHeight = 0.82;
constexpr double kHeadAboveNeck = 0.10;
constexpr double kUpperArm = 0.186;
constexpr double kForearm = 0.146;
constexpr double kShoulderHalfWidth = 0.115;
constexpr double kHipHalfWidth = 0.05;

struct BodyFrame {
  Eigen::Vector3d forward, right, up;
};

BodyFrame body_frame(double facing_rad) {
  BodyFrame f;
  f.forward = Eigen::Vector3d(std::cos(facing_rad), std::sin(facing_rad), 0.0);
  f.right = Eigen::Vector3d(std::sin(facing_rad), -std::cos(facing_rad), 0.0);
  f.up = Eigen::Vector3d::UnitZ();
  return f;
}

// Two-link inverse kinematics: the elbow for a hand at `target`, bending down and outwards.
void solve_arm(const Eigen::Vector3d& shoulder, const Eigen::Vector3d& target, double upper, double fore,
               const Eigen::Vector3d& outward, Eigen::Vector3d& elbow, Eigen::Vector3d& hand) {
  Eigen::Vector3d reach = target - shoulder;
  double distance = reach.norm();
  const Eigen::Vector3d direction = distance > 1e-9 ? Eigen::Vector3d(reach / distance) : Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
  distance = std::clamp(distance, std::abs(upper - fore) + 1e-3, upper + fore - 1e-3);
  hand = shoulder + distance * direction;
  const double along = (upper * upper - fore * fore + distance * distance) / (2 * distance);
  const double across = std::sqrt(std::max(upper * upper - along * along, 0.0));
  Eigen::Vector3d pole = -Eigen::Vector3d::UnitZ() + 0.6 * outward;
  pole -= pole.dot(direction) * direction;
  if (pole.norm() < 1e-9) pole = outward;
  elbow = shoulder + along * direction + across * pole.normalized();
}

Part capsule_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, const Material& material) {
  Part part;
  const Eigen::Vector3d axis = b - a;
  const double length = axis.norm();
  part.shape = Shape::capsule(radius, 0.5 * length);
  part.T_object_part = Eigen::Isometry3d::Identity();
  if (length > 1e-9) {
    part.T_object_part.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length).toRotationMatrix();
  }
  part.T_object_part.translation() = 0.5 * (a + b);
  part.material = material;
  return part;
}

Part sphere_at(const Eigen::Vector3d& centre, double radius, const Material& material) {
  Part part;
  part.shape = Shape::sphere(radius);
  part.T_object_part.translation() = centre;
  part.material = material;
  return part;
}

PersonPose pose_with(const Person& person, double floor_z, const Eigen::Vector2d& position, double lean_rad,
                     double twist_rad) {
  const double h = person.height_m;
  const BodyFrame f = body_frame(person.facing_rad + twist_rad);
  PersonPose pose;
  const Eigen::Vector3d ground(position.x(), position.y(), floor_z);
  pose.pelvis = ground + kHipHeight * h * f.up;
  // The torso pivots forward about the hips.
  const Eigen::Vector3d torso_axis = std::cos(lean_rad) * f.up + std::sin(lean_rad) * f.forward;
  pose.neck = pose.pelvis + (kNeckHeight - kHipHeight) * h * torso_axis;
  pose.head = pose.neck + kHeadAboveNeck * h * torso_axis;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1.0 : 1.0;
    pose.hip[side] = pose.pelvis + sign * kHipHalfWidth * h * f.right;
    pose.foot[side] = ground + sign * kHipHalfWidth * h * f.right + 0.05 * f.up;
    pose.shoulder[side] = pose.neck - 0.02 * h * torso_axis + sign * kShoulderHalfWidth * h * f.right;
  }
  return pose;
}

}  // namespace

PersonPose rest_pose(const Person& person, double floor_z) {
  PersonPose pose = pose_with(person, floor_z, person.position_m, 0.0, 0.0);
  const BodyFrame f = body_frame(person.facing_rad);
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1.0 : 1.0;
    const Eigen::Vector3d target = pose.shoulder[side] - 0.33 * person.height_m * f.up + sign * 0.03 * f.right;
    solve_arm(pose.shoulder[side], target, kUpperArm * person.height_m, kForearm * person.height_m,
              sign * f.right, pose.elbow[side], pose.hand[side]);
  }
  return pose;
}

PersonPose pose_person(const Person& person, const Bench& bench, const Eigen::Isometry3d& T_room_bench,
                       std::uint64_t seed, int person_index, int frame) {
  RandomStream random(hash_keys(seed, 0x9e50aULL, static_cast<std::uint64_t>(person_index),
                                static_cast<std::uint64_t>(frame)));
  const double floor_z = T_room_bench.translation().z() - bench.height_m;
  const BodyFrame facing = body_frame(person.facing_rad);
  const Eigen::Vector2d step = random.uniform(-0.15, 0.15) * facing.right.head<2>() +
                               random.uniform(-0.05, 0.05) * facing.forward.head<2>();
  const double lean = random.uniform(0.12, 0.55);
  const double twist = random.uniform(-0.25, 0.25);
  PersonPose pose = pose_with(person, floor_z, person.position_m + step, lean, twist);
  const BodyFrame f = body_frame(person.facing_rad + twist);
  const Eigen::Isometry3d T_bench_room = T_room_bench.inverse();
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1.0 : 1.0;
    Eigen::Vector3d target;
    if (random.uniform() < 0.2) {
      target = pose.shoulder[side] - 0.33 * person.height_m * f.up + sign * 0.05 * f.right;  // hanging
    } else {
      // A point in front of the shoulder, clamped to the table top, a little above it.
      const Eigen::Vector3d ahead = pose.shoulder[side] + random.uniform(0.25, 0.6) * f.forward +
                                    sign * random.uniform(-0.05, 0.3) * f.right;
      Eigen::Vector3d on_bench = T_bench_room * ahead;
      on_bench.x() = std::clamp(on_bench.x(), -0.5 * bench.length_m + 0.05, 0.5 * bench.length_m - 0.05);
      on_bench.y() = std::clamp(on_bench.y(), -0.5 * bench.depth_m + 0.05, 0.5 * bench.depth_m - 0.05);
      on_bench.z() = random.uniform(0.04, 0.25);
      target = T_room_bench * on_bench;
    }
    solve_arm(pose.shoulder[side], target, kUpperArm * person.height_m, kForearm * person.height_m,
              sign * f.right, pose.elbow[side], pose.hand[side]);
  }
  return pose;
}

std::vector<Part> person_parts(const Person& person, const PersonPose& pose) {
  const double h = person.height_m;
  std::vector<Part> parts;
  parts.reserve(13);
  for (int side = 0; side < 2; ++side) {
    parts.push_back(capsule_between(pose.foot[side], pose.hip[side], 0.04 * h, person.clothing));
  }
  // The torso is wider than deep: two capsules side by side.
  const Eigen::Vector3d across = 0.5 * (pose.shoulder[1] - pose.shoulder[0]);
  for (double k : {-0.35, 0.35}) {
    parts.push_back(capsule_between(pose.pelvis + k * across, pose.neck + k * across, 0.07 * h, person.clothing));
  }
  parts.push_back(sphere_at(pose.head, 0.065 * h, person.hair));
  for (int side = 0; side < 2; ++side) {
    parts.push_back(capsule_between(pose.shoulder[side], pose.elbow[side], 0.028 * h, person.clothing));
    parts.push_back(capsule_between(pose.elbow[side], pose.hand[side], 0.022 * h, person.skin));
    parts.push_back(sphere_at(pose.hand[side], 0.027 * h, person.skin));
  }
  return parts;
}

}  // namespace recal::sim
