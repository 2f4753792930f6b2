#include "pcl_multi_scale.hpp"

#include <pcl/common/common.h>
#include <pcl/common/transforms.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include "recal/core/pose.hpp"

namespace recal::peers {
namespace {

using NormalCloud = pcl::PointCloud<pcl::PointNormal>;

constexpr std::array<double, 3> kVoxelsM = {0.04, 0.02, 0.01};  // coarse to fine
constexpr double kCorrespondencePerVoxel = 2.5;
constexpr double kNormalRadiusPerVoxel = 3.0;
constexpr int kNormalNeighbours = 30;
constexpr int kMaxIterationsPerScale = 60;
// PCL's ICP stops when an update moves less than this (squared: 1e-6 m) and turns less than single precision
// resolves, or when the correspondences' MSE changes by less than 1e-12 m^2 (its default).
constexpr double kSquaredUpdateEpsilonM2 = 1e-12;
// GICP's stop test compares every pose entry's change in one outer iteration with these (translation [m], rotation
// matrix entries); PCL's defaults (5e-4 m, 2e-3) stop while an iteration still moves the pose by up to half a
// millimetre, more than the unmoved cells' 0.3 mm tolerance.
constexpr double kGicpTranslationEpsilonM = 1e-5;
constexpr double kGicpRotationEpsilon = 1e-5;

double correspondence_distance(double voxel) { return kCorrespondencePerVoxel * voxel; }

// pcl::VoxelGrid keeps the centroid of the points in each voxel (Open3D's voxel_down_sample does too). It indexes
// voxels with 32-bit integers and, where the grid would overflow them, returns the cloud unfiltered with only a
// warning: refuse that instead, so that no scale silently runs on the full cloud.
XyzCloud::Ptr voxel_down(const XyzCloud::ConstPtr& cloud, double voxel) {
  pcl::PointXYZ low, high;
  pcl::getMinMax3D(*cloud, low, high);
  const auto cells = [voxel](float a, float b) { return static_cast<std::int64_t>((b - a) / voxel) + 1; };
  if (cells(low.x, high.x) * cells(low.y, high.y) * cells(low.z, high.z) >
      std::numeric_limits<std::int32_t>::max()) {
    throw std::runtime_error("a cloud too large for pcl::VoxelGrid at " + std::to_string(voxel) + " m voxels");
  }
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  const auto leaf = static_cast<float>(voxel);
  grid.setLeafSize(leaf, leaf, leaf);
  auto out = pcl::make_shared<XyzCloud>();
  grid.filter(*out);
  return out;
}

// Normals as Open3D's KDTreeSearchParamHybrid(radius = 3 voxels, max_nn = 30) gives them: the plane of the 30
// nearest points within the radius (FLANN's radius search with a neighbour cap keeps the nearest). Flipped towards
// the camera centre (the cloud's origin); point-to-plane does not depend on the sign. A point with fewer than 3
// neighbours has no plane and is left out.
NormalCloud::Ptr with_normals(const XyzCloud::ConstPtr& down, double voxel) {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(down);
  auto out = pcl::make_shared<NormalCloud>();
  out->reserve(down->size());
  pcl::Indices neighbours;
  std::vector<float> squared_distances;
  for (const pcl::PointXYZ& p : *down) {
    tree.radiusSearch(p, kNormalRadiusPerVoxel * voxel, neighbours, squared_distances, kNormalNeighbours);
    Eigen::Vector4f plane;
    float curvature = 0;
    if (!pcl::computePointNormal(*down, neighbours, plane, curvature)) continue;
    pcl::PointNormal q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.normal_x = plane[0];
    q.normal_y = plane[1];
    q.normal_z = plane[2];
    q.curvature = curvature;
    pcl::flipNormalTowardsViewpoint(p, 0.0F, 0.0F, 0.0F, q.normal_x, q.normal_y, q.normal_z);
    out->push_back(q);
  }
  return out;
}

// Open3D's fitness: the share of source points whose nearest target point is within `distance` after `T`.
template <typename Point>
double fitness(const pcl::PointCloud<Point>& source, const typename pcl::PointCloud<Point>::ConstPtr& target,
               const Eigen::Matrix4f& T, double distance) {
  if (source.empty() || target->empty()) return 0;
  pcl::KdTreeFLANN<Point> tree;
  tree.setInputCloud(target);
  pcl::PointCloud<Point> moved;
  pcl::transformPointCloud(source, moved, T);
  pcl::Indices nearest(1);
  std::vector<float> squared_distance(1);
  std::size_t inliers = 0;
  for (const Point& p : moved) {
    if (tree.nearestKSearch(p, 1, nearest, squared_distance) == 1 && squared_distance[0] <= distance * distance) {
      ++inliers;
    }
  }
  return static_cast<double>(inliers) / static_cast<double>(source.size());
}

Eigen::Isometry3d to_pose(const Eigen::Matrix4f& T) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = nearest_rotation(T.topLeftCorner<3, 3>().cast<double>());
  pose.translation() = T.topRightCorner<3, 1>().cast<double>();
  return pose;
}

// One scale: `registration` (its own settings already made) aligns `source` to `target` from `guess` with the scale's
// gate and iteration budget; returns its pose and the fitness there.
template <typename Point, typename Registration>
std::pair<Eigen::Matrix4f, double> align_scale(Registration& registration,
                                               const typename pcl::PointCloud<Point>::Ptr& source,
                                               const typename pcl::PointCloud<Point>::Ptr& target, double voxel,
                                               const Eigen::Matrix4f& guess) {
  registration.setInputSource(source);
  registration.setInputTarget(target);
  registration.setMaxCorrespondenceDistance(correspondence_distance(voxel));
  registration.setMaximumIterations(kMaxIterationsPerScale);
  pcl::PointCloud<Point> aligned;
  registration.align(aligned, guess);
  const Eigen::Matrix4f T = registration.getFinalTransformation();
  return {T, fitness<Point>(*source, target, T, correspondence_distance(voxel))};
}

// Runs `scale(voxel, T)` over kVoxelsM, each scale from the pose the coarser one ended at; the fitness is the
// finest scale's.
template <typename Scale>
PclRegistration coarse_to_fine(Scale&& scale) {
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  double last_fitness = 0;
  for (const double voxel : kVoxelsM) std::tie(T, last_fitness) = scale(voxel, T);
  return {to_pose(T), last_fitness};
}

}  // namespace

PclRegistration pcl_point_to_plane(const XyzCloud::ConstPtr& source, const XyzCloud::ConstPtr& target) {
  return coarse_to_fine([&](double voxel, const Eigen::Matrix4f& T) {
    pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
    icp.setTransformationEpsilon(kSquaredUpdateEpsilonM2);
    return align_scale<pcl::PointNormal>(icp, with_normals(voxel_down(source, voxel), voxel),
                                         with_normals(voxel_down(target, voxel), voxel), voxel, T);
  });
}

PclRegistration pcl_gicp(const XyzCloud::ConstPtr& source, const XyzCloud::ConstPtr& target) {
  return coarse_to_fine([&](double voxel, const Eigen::Matrix4f& T) {
    pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
    gicp.setTransformationEpsilon(kGicpTranslationEpsilonM);
    gicp.setRotationEpsilon(kGicpRotationEpsilon);
    return align_scale<pcl::PointXYZ>(gicp, voxel_down(source, voxel), voxel_down(target, voxel), voxel, T);
  });
}

}  // namespace recal::peers
