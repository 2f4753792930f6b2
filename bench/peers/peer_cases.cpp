#include "peer_cases.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/geometry/filters.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "work_cell_pair.hpp"

namespace recal::peers {
namespace {

constexpr float kPlaneEpsilon = 1e-3f;  // GICP regularisation (Segal et al. 2009, sec. III-B), every library alike

// Keeps the valid points whose normal is defined and gives each the GICP covariance of its normal,
// C = R diag(epsilon, 1, 1) R^T = I - (1 - epsilon) n n^T (Segal et al. 2009; recal's and Open3D's convention,
// and what PCL computes from its own k = 20 neighbourhoods).
PointCloud finish(const PointCloud& cloud) {
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.is_valid(i) && cloud.points[i].allFinite() && cloud.normals[i].allFinite()) keep.push_back(i);
  }
  PointCloud out = select(cloud, keep);
  out.covariances.resize(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Eigen::Vector3f& n = out.normals[i];
    out.covariances[i] = Eigen::Matrix3f::Identity() - (1.0f - kPlaneEpsilon) * n * n.transpose();
  }
  return out;
}

// As finish(), but keeps the pixel grid: pixels without a defined normal become invalid.
PointCloud finish_organized(PointCloud cloud) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.covariances.assign(cloud.size(), Eigen::Matrix3f::Zero());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.is_valid(i) && cloud.normals[i].allFinite()) {
      const Eigen::Vector3f& n = cloud.normals[i];
      cloud.covariances[i] = Eigen::Matrix3f::Identity() - (1.0f - kPlaneEpsilon) * n * n.transpose();
    } else {
      cloud.valid[i] = 0;
      cloud.points[i].setConstant(nan);
      cloud.normals[i].setConstant(nan);
    }
  }
  return cloud;
}

// k = 20 nearest-neighbour PCA normals (the usual choice in PCL and Open3D examples), towards `viewpoint`.
PointCloud with_knn_normals(PointCloud cloud, const Eigen::Vector3f& viewpoint) {
  NormalOptions options;
  options.k = 20;
  options.viewpoint = viewpoint;
  estimate_normals(cloud, options);
  return finish(cloud);
}

PointCloud read_bunny(const std::filesystem::path& shared_data, const std::string& file) {
  const std::filesystem::path path = shared_data / "pcl_bunny" / file;
  if (!std::filesystem::exists(path)) {
    throw Error(path.string(), "not found (set RECAL_SHARED_DATA to the shared data root)");
  }
  PointCloud cloud = read_point_cloud(path);
  cloud.normals.clear();  // bun0.pcd carries PCL's normals; every case uses recal's, estimated the same way
  return cloud;
}

PeerCase bun0_bun4(const std::filesystem::path& shared_data) {
  PeerCase c;
  c.name = "bun0_bun4";
  c.description = "PCL bunny scans bun0 -> bun4, identity start (34 deg away)";
  // Each scan is in its own scanner frame with the scanner on the +z side.
  const Eigen::Vector3f viewpoint(0, 0, 1);
  c.source = with_knn_normals(read_bunny(shared_data, "bun0.pcd"), viewpoint);
  c.target = with_knn_normals(read_bunny(shared_data, "bun4.pcd"), viewpoint);
  Eigen::Matrix4d truth;  // PCL's test_registration.cpp, bun0_to_bun4_groundtruth (SOURCE.md)
  truth << 0.825336, 0, -0.564642, 0.037267, 0, 1, 0, 0, 0.564642, 0, 0.825336, 0.038325, 0, 0, 0, 1;
  c.truth_T_target_source = to_pose_checked(truth, "bun0_to_bun4 ground truth", 1e-5);
  c.max_correspondence_distance_m = 0.05;
  c.ndt_resolution_m = 0.05;  // a third of the bunny: cells hold the 6 points NDT needs
  c.ndt_coarse_to_fine_m = {0.1, 0.05, 0.02};
  return c;
}

PeerCase bunny_motion(const std::filesystem::path& shared_data) {
  PeerCase c;
  c.name = "bunny_motion";
  c.description = "bunny.pcd against itself moved by 15 deg and 3 cm, identity start";
  const Eigen::Vector3f viewpoint(0, 0, 1);
  const PointCloud bunny = read_bunny(shared_data, "bunny.pcd");
  c.truth_T_target_source =
      make_pose(Eigen::Vector3d(1, 2, -1).normalized(), deg_to_rad(15.0), Eigen::Vector3d(0.02, -0.015, 0.015));
  c.target = with_knn_normals(bunny, viewpoint);
  c.source = with_knn_normals(transformed(bunny, c.truth_T_target_source.inverse()),
                              (c.truth_T_target_source.inverse().cast<float>() * viewpoint));
  c.max_correspondence_distance_m = 0.05;
  c.ndt_resolution_m = 0.05;  // a third of the bunny: cells hold the 6 points NDT needs
  c.ndt_coarse_to_fine_m = {0.1, 0.05, 0.02};
  return c;
}

// The camera bump of the work-cell cases: 2.7 cm and 2.7 degrees.
const WorkCellPair& work_cell() {
  static const WorkCellPair pair = make_work_cell_pair("tx=0.02,ty=-0.015,tz=0.01,rx_deg=1.5,ry_deg=-1,rz_deg=2");
  return pair;
}

PeerCase work_cell_voxelized(int voxel_cm) {
  const WorkCellPair& pair = work_cell();
  const float voxel_m = static_cast<float>(voxel_cm) * 0.01f;
  PeerCase c;
  c.name = "workcell_" + std::to_string(voxel_cm) + "cm";
  c.description = "simulated Kinect v2 work-cell pair, " + std::to_string(voxel_cm) + " cm voxel grid";
  c.source = with_knn_normals(voxel_grid(pair.moved, voxel_m), Eigen::Vector3f::Zero());
  c.target = with_knn_normals(voxel_grid(pair.reference, voxel_m), Eigen::Vector3f::Zero());
  c.truth_T_target_source = pair.T_reference_moved;
  // The gate has to reach the neighbouring voxel: at least two voxel edges.
  c.max_correspondence_distance_m = std::max(0.05, 2.0 * voxel_m);
  // At least a few voxels per NDT cell edge, so that cells hold the 6 points NDT needs.
  c.ndt_resolution_m = std::max(0.1, 4.0 * voxel_m);
  return c;
}

PeerCase work_cell_full() {
  const WorkCellPair& pair = work_cell();
  PeerCase c;
  c.name = "workcell_full";
  c.description = "simulated Kinect v2 work-cell pair, full 512x424 frames";
  // Organized frames: 5 x 5 pixel-window PCA (recal's fast path for frames), skipping depth jumps over 5 cm.
  NormalOptions options;
  PointCloud source = pair.moved, target = pair.reference;
  estimate_normals(source, options);
  estimate_normals(target, options);
  c.organized_source = finish_organized(source);
  c.organized_target = finish_organized(target);
  c.target_intrinsics = pair.calibration.camera;
  c.source = finish(c.organized_source);
  c.target = finish(c.organized_target);
  c.truth_T_target_source = pair.T_reference_moved;
  c.max_correspondence_distance_m = 0.05;
  c.ndt_resolution_m = 0.1;
  return c;
}

}  // namespace

std::vector<std::string> all_case_names() {
  return {"bun0_bun4", "bunny_motion", "workcell_1cm", "workcell_3cm", "workcell_5cm", "workcell_full"};
}

PeerCase make_case(const std::string& name, const std::filesystem::path& shared_data) {
  if (name == "bun0_bun4") return bun0_bun4(shared_data);
  if (name == "bunny_motion") return bunny_motion(shared_data);
  if (name == "workcell_1cm") return work_cell_voxelized(1);
  if (name == "workcell_3cm") return work_cell_voxelized(3);
  if (name == "workcell_5cm") return work_cell_voxelized(5);
  if (name == "workcell_full") return work_cell_full();
  throw Error("recal-peers: unknown case '" + name + "'", ErrorKind::kUsage);
}

}  // namespace recal::peers
