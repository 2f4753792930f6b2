#include "bunny_common.hpp"

#include "recal/core/error.hpp"
#include "recal/lab/study_parameters.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/io/point_cloud_io.hpp"

namespace recal::experiments {

PointCloud load_bunny_scan(const std::filesystem::path& data_dir, const std::string& file) {
  const std::filesystem::path path = data_dir / "pcl_bunny" / file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error(path.string(), "bunny scan not found (pass the shared data directory with --data)");
  }
  PointCloud cloud = drop_invalid(read_point_cloud(path));
  cloud.normals.clear();  // bun0.pcd ships PCL's normals; every scan gets the same estimator here
  NormalOptions normals;
  normals.k = 20;
  normals.viewpoint = kBunnyScannerViewpoint;
  estimate_normals(cloud, normals);
  return cloud;
}

std::vector<MethodSpec> bunny_methods(std::uint64_t seed) {
  std::vector<MethodSpec> methods;
  for (RegistrationMethod m :
       {RegistrationMethod::kIcp, RegistrationMethod::kNicp, RegistrationMethod::kGicp, RegistrationMethod::kNdt}) {
    methods.push_back(MethodSpec{to_string(m), study_bunny_settings(m), std::nullopt});
  }
  // recal's pipeline: FPFH + RANSAC at the scans' 6 mm sampling (docs/GLOBAL_REGISTRATION.md), then GICP gated at
  // three voxels (the coarse pose is good to about one) with recal's default stopping rule.
  MethodSpec global_fine;
  global_fine.name = "global+fine";
  GlobalRegistrationOptions global;
  global.voxel_m = 0.006f;
  global.ransac.seed = seed;
  global_fine.global = global;
  RegistrationSettings fine;
  fine.method = RegistrationMethod::kGicp;
  fine.max_correspondence_distance_m = 0.018;
  fine.criteria.max_iterations = 100;
  global_fine.fine = fine;
  methods.push_back(global_fine);
  return methods;
}

}  // namespace recal::experiments
