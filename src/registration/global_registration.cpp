#include "recal/registration/global_registration.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "recal/core/error.hpp"
#include "recal/geometry/filters.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal {

namespace {

// A length option left at 0 becomes `factor` x voxel_m.
float scaled(float value, float factor, float voxel) { return value > 0 ? value : factor * voxel; }

void check_options(const GlobalRegistrationOptions& o, const char* where) {
  auto fail = [&](const std::string& what) { throw Error(std::string(where) + ": " + what, ErrorKind::kUsage); };
  if (!(o.voxel_m >= 0) || !std::isfinite(o.voxel_m)) fail("voxel_m must be positive (or kAutoVoxel) and finite");
  if (!(o.auto_spacing_factor > 0) || !std::isfinite(o.auto_spacing_factor)) {
    fail("auto_spacing_factor must be positive and finite");
  }
  if (o.auto_max_points < 1) fail("auto_max_points must be at least 1");
  if (o.source_viewpoint.has_value() != o.target_viewpoint.has_value()) {
    fail("set both viewpoints or neither (the two clouds' normals must be oriented by the same rule)");
  }
  for (const float length : {o.normal_radius_m, o.feature_radius_m, o.inlier_threshold_m, o.min_sample_spread_m}) {
    if (!(length >= 0) || !std::isfinite(length)) fail("lengths must be >= 0 and finite");
  }
  if (o.normal_k < 3) fail("normal_k must be >= 3");
  if (o.feature_max_neighbors < 0) fail("feature_max_neighbors must be >= 0");
  if (o.num_threads < 1) fail("num_threads must be >= 1");
}

// The valid, finite points of `cloud`, as an unorganized cloud of positions.
PointCloud positions_of(const PointCloud& cloud) {
  PointCloud out;
  out.points.reserve(cloud.count_valid());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.is_valid(i) && cloud.points[i].allFinite()) out.points.push_back(cloud.points[i]);
  }
  out.width = out.points.size();
  return out;
}

// Median distance [m] from up to 1000 evenly spread points to their nearest other point; 0 when no two points
// differ.
float median_spacing_m(const PointCloud& positions) {
  const KdTree tree(positions);
  const std::size_t n = positions.size();
  const std::size_t samples = std::min<std::size_t>(n, 1000);
  std::vector<float> distances;
  distances.reserve(samples);
  std::vector<Neighbor> nearest;
  for (std::size_t k = 0; k < samples; ++k) {
    const Eigen::Vector3f& p = positions.points[k * n / samples];
    tree.knn(p, 2, nearest);  // the point itself and its nearest other one (duplicates give 0: skipped)
    for (const Neighbor& nb : nearest) {
      if (nb.distance_sq > 0) {
        distances.push_back(std::sqrt(nb.distance_sq));
        break;
      }
    }
  }
  if (distances.empty()) return 0.0f;
  const auto middle = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2);
  std::nth_element(distances.begin(), middle, distances.end());
  return *middle;
}

}  // namespace

float auto_voxel_m(const PointCloud& cloud, const GlobalRegistrationOptions& options) {
  check_options(options, "auto_voxel_m");
  cloud.check_consistent("auto_voxel_m");
  const PointCloud positions = positions_of(cloud);
  const float spacing_m = median_spacing_m(positions);
  if (!(spacing_m > 0)) {
    throw Error("auto_voxel_m: the cloud has fewer than two distinct valid points, so it has no point spacing (set "
                "voxel_m)");
  }
  float voxel = options.auto_spacing_factor * spacing_m;
  const auto budget = static_cast<double>(options.auto_max_points);
  for (int count = 0; count < 5; ++count) {
    const auto occupied = static_cast<double>(voxel_grid(positions, voxel).size());
    if (occupied <= budget) break;
    voxel *= static_cast<float>(std::sqrt(occupied / budget));  // a surface's voxel count falls as 1 / edge^2
  }
  return voxel;
}

const char* to_string(GlobalRegistrationStatus status) {
  switch (status) {
    case GlobalRegistrationStatus::kSuccess:
      return "success";
    case GlobalRegistrationStatus::kTooFewFeatures:
      return "too_few_features";
    case GlobalRegistrationStatus::kTooFewMatches:
      return "too_few_matches";
    case GlobalRegistrationStatus::kNoConsensus:
      return "no_consensus";
  }
  return "unknown";
}

FeatureCloud prepare_feature_cloud(const PointCloud& cloud, const std::optional<Eigen::Vector3f>& viewpoint,
                                   const GlobalRegistrationOptions& options) {
  GlobalRegistrationOptions own = options;
  own.source_viewpoint = own.target_viewpoint = std::nullopt;  // this call's viewpoint is the argument
  check_options(own, "prepare_feature_cloud");
  cloud.check_consistent("prepare_feature_cloud");
  if (cloud.count_valid() == 0) throw Error("prepare_feature_cloud: the cloud has no valid points");
  if (viewpoint && !viewpoint->allFinite()) {
    throw Error("prepare_feature_cloud: viewpoint is not finite", ErrorKind::kUsage);
  }

  FeatureCloud out;
  out.voxel_m = options.voxel_m > 0 ? options.voxel_m : auto_voxel_m(cloud, own);
  const PointCloud valid = cloud.organized() ? drop_invalid(cloud) : cloud;
  out.cloud = options.downsample ? voxel_grid(valid, out.voxel_m) : valid;

  NormalOptions normal_options;
  normal_options.k = options.normal_k;
  normal_options.max_radius_m = scaled(options.normal_radius_m, 2.0f, out.voxel_m);
  if (viewpoint) {
    normal_options.viewpoint = *viewpoint;
  } else {
    normal_options.orientation = NormalOrientation::kConsistent;
  }
  normal_options.num_threads = options.num_threads;
  out.cloud.normals.clear();
  estimate_normals(out.cloud, normal_options);

  FpfhOptions fpfh_options;
  fpfh_options.radius_m = scaled(options.feature_radius_m, 5.0f, out.voxel_m);
  fpfh_options.max_neighbors = options.feature_max_neighbors;
  fpfh_options.num_threads = options.num_threads;
  out.features = compute_fpfh(out.cloud, fpfh_options);
  return out;
}

GlobalRegistrationResult register_global(const FeatureCloud& source, const FeatureCloud& target,
                                         const GlobalRegistrationOptions& options) {
  check_options(options, "register_global");
  for (const FeatureCloud* f : {&source, &target}) {
    if (f->features.size() != f->cloud.size()) {
      throw Error("register_global: " + std::to_string(f->features.size()) + " descriptors for " +
                      std::to_string(f->cloud.size()) + " points (prepare_feature_cloud makes one per point)",
                  ErrorKind::kUsage);
    }
    if (!(f->voxel_m > 0) || !std::isfinite(f->voxel_m)) {
      throw Error("register_global: a feature cloud without its sampling scale (prepare_feature_cloud sets it)",
                  ErrorKind::kUsage);
    }
  }
  const float voxel = std::max(source.voxel_m, target.voxel_m);
  GlobalRegistrationResult result;
  result.voxel_m = voxel;
  result.num_source_points = source.cloud.size();
  result.num_target_points = target.cloud.size();
  result.num_source_features = source.features.count_valid();
  result.num_target_features = target.features.count_valid();
  const auto min_inliers = static_cast<std::size_t>(std::max(3, options.ransac.min_inliers));
  if (result.num_source_features < min_inliers || result.num_target_features < min_inliers) {
    result.status = GlobalRegistrationStatus::kTooFewFeatures;
    return result;
  }

  FeatureMatchOptions matching = options.matching;
  matching.num_threads = options.num_threads;
  const std::vector<FeatureMatch> matches = match_features(source.features, target.features, matching);
  result.num_matches = matches.size();
  if (matches.size() < min_inliers) {
    result.status = GlobalRegistrationStatus::kTooFewMatches;
    return result;
  }

  std::vector<Eigen::Vector3d> source_points, target_points;
  source_points.reserve(matches.size());
  target_points.reserve(matches.size());
  for (const FeatureMatch& m : matches) {
    source_points.push_back(source.cloud.points[m.source].cast<double>());
    target_points.push_back(target.cloud.points[m.target].cast<double>());
  }
  RansacOptions ransac = options.ransac;
  ransac.inlier_threshold_m = scaled(options.inlier_threshold_m, 1.5f, voxel);
  ransac.min_sample_spread_m = scaled(options.min_sample_spread_m, 2.0f, voxel);
  const RansacResult pose = ransac_pose(source_points, target_points, ransac);
  result.ransac_iterations = pose.iterations;
  result.log10_false_alarms = pose.log10_false_alarms;
  if (!pose.success) {
    result.status = GlobalRegistrationStatus::kNoConsensus;
    return result;
  }
  result.status = GlobalRegistrationStatus::kSuccess;
  result.T_target_source = pose.T_target_source;
  result.num_inliers = pose.inliers.size();

  // Fitness over the downsampled clouds: per-point distances first, summed in index order, so the value does not
  // depend on the thread count.
  const KdTree target_tree(target.cloud);
  const float threshold_sq = static_cast<float>(ransac.inlier_threshold_m * ransac.inlier_threshold_m);
  const Eigen::Isometry3f T = pose.T_target_source.cast<float>();
  const int count = static_cast<int>(source.cloud.size());
  std::vector<float> distance_sq(source.cloud.size(), -1.0f);
#pragma omp parallel for num_threads(options.num_threads) schedule(static) if (options.num_threads > 1 && count >= 4096)
  for (int i = 0; i < count; ++i) {
    const auto si = static_cast<std::size_t>(i);
    if (!source.cloud.is_valid(si) || !source.cloud.points[si].allFinite()) continue;
    Neighbor nearest;
    if (target_tree.nearest(T * source.cloud.points[si], nearest, threshold_sq)) distance_sq[si] = nearest.distance_sq;
  }
  std::size_t overlapping = 0, considered = 0;
  double sum_sq = 0;
  for (std::size_t i = 0; i < distance_sq.size(); ++i) {
    if (source.cloud.is_valid(i) && source.cloud.points[i].allFinite()) ++considered;
    if (distance_sq[i] < 0) continue;
    ++overlapping;
    sum_sq += distance_sq[i];
  }
  result.fitness = considered ? static_cast<double>(overlapping) / static_cast<double>(considered) : 0.0;
  result.inlier_rmse_m = overlapping ? std::sqrt(sum_sq / static_cast<double>(overlapping)) : 0.0;
  return result;
}

GlobalRegistrationResult register_global(const PointCloud& source, const PointCloud& target,
                                         const GlobalRegistrationOptions& options) {
  check_options(options, "register_global");
  GlobalRegistrationOptions common = options;
  if (!(common.voxel_m > 0)) common.voxel_m = std::max(auto_voxel_m(source, options), auto_voxel_m(target, options));
  const FeatureCloud prepared_source = prepare_feature_cloud(source, options.source_viewpoint, common);
  const FeatureCloud prepared_target = prepare_feature_cloud(target, options.target_viewpoint, common);
  return register_global(prepared_source, prepared_target, common);
}

}  // namespace recal
