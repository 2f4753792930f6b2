#pragma once
// The inputs of the peer comparison. Every case carries its clouds with normals and GICP covariances already
// computed by recal (so no library is timed for them and all see the same ones), its ground truth, the initial
// guess, the correspondence gate and the NDT cell edge.
//
//   bun0_bun4        PCL's bunny scans bun0 -> bun4 (397 / 361 points), ground truth from PCL's tests
//                    (../shared/data/pcl_bunny/SOURCE.md), from the identity (a 34 degree rotation away)
//   bunny_motion     bunny.pcd (397 points) against itself moved by a known motion (15 degrees, 3 cm)
//   workcell_<N>cm   the simulated Kinect v2 work-cell pair (work_cell_pair.hpp), both frames voxelized at N cm
//   workcell_full    the same pair at full resolution (512 x 424 frames), also as organized frames

#include <filesystem>
#include <string>
#include <vector>

#include "peer_method.hpp"

namespace recal::peers {

/// Names of all cases, in report order.
std::vector<std::string> all_case_names();

/// Builds the named case. `shared_data` is the root of the shared datasets (for the bunny cases). Throws
/// recal::Error for an unknown name or a missing file.
PeerCase make_case(const std::string& name, const std::filesystem::path& shared_data);

}  // namespace recal::peers
