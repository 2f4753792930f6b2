#pragma once
// What the bunny experiments share: loading a PCL bunny scan with normals, the scanner's viewpoint and the methods.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "recal/core/point_cloud.hpp"
#include "recal/lab/methods.hpp"

namespace recal::experiments {

/// The Stanford scans were taken from the +z side of the bunny (docs/GLOBAL_REGISTRATION.md): normals point there.
inline const Eigen::Vector3f kBunnyScannerViewpoint(0.0f, 0.0f, 1.0f);

/// data_dir / "pcl_bunny" / file, with k-NN PCA normals (k = 20) oriented towards the scanner. Throws recal::Error
/// (kBadInput) naming the file when it is missing or unreadable.
PointCloud load_bunny_scan(const std::filesystem::path& data_dir, const std::string& file);

/// ICP, NICP, GICP, NDT with the study's phase-1 parameters, then global+fine (RANSAC seeded with `seed`).
std::vector<MethodSpec> bunny_methods(std::uint64_t seed);

}  // namespace recal::experiments
