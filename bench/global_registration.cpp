// Global registration micro-benchmarks: RANSAC on putative matches, FPFH, mutual feature matching and the whole
// coarse pipeline, on the PCL bunny scans and on a synthetic work cell.
//
//   build/bench/bench_global_registration [--benchmark_filter=Ransac]
//
// Real-data benchmarks skip (with a message) when ../shared/data is missing; RECAL_SHARED_DATA overrides.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "recal/core/pose.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "recal/registration/fpfh.hpp"
#include "recal/registration/fpfh_matching.hpp"
#include "recal/registration/global_registration.hpp"
#include "recal/registration/ransac.hpp"
#include "support/box_scenes.hpp"

namespace recal {
namespace {

// `count` matches in a 1 m volume, a fraction `outliers` of them wrong, 2 mm noise on the right ones.
void make_matches(std::size_t count, double outliers, std::vector<Eigen::Vector3d>& source,
                  std::vector<Eigen::Vector3d>& target) {
  const Eigen::Isometry3d T = make_pose_rpy(0.4, -1.1, 2.5, Eigen::Vector3d(0.8, -1.3, 0.25));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> noise(0, 0.002);
  const auto num_inliers = count - static_cast<std::size_t>(outliers * static_cast<double>(count));
  for (std::size_t i = 0; i < count; ++i) {
    source.emplace_back(u(rng), u(rng), u(rng) + 1.5);
    target.push_back(i < num_inliers ? Eigen::Vector3d(T * source.back() + Eigen::Vector3d(noise(rng), noise(rng),
                                                                                         noise(rng)))
                                     : Eigen::Vector3d(T * Eigen::Vector3d(u(rng), u(rng), u(rng) + 1.5)));
  }
}

// Args: number of matches, outlier percentage, significance check (0/1).
void BM_RansacPose(benchmark::State& state) {
  std::vector<Eigen::Vector3d> source, target;
  make_matches(static_cast<std::size_t>(state.range(0)), static_cast<double>(state.range(1)) / 100.0, source,
               target);
  RansacOptions options;
  options.inlier_threshold_m = 0.01;
  options.max_false_alarms = state.range(2) ? 1e-6 : 0.0;
  RansacResult result;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    options.seed = seed++;  // a fresh draw sequence each time, so the mean covers the spread of stopping times
    result = ransac_pose(source, target, options);
    benchmark::DoNotOptimize(result);
  }
  state.counters["iterations"] = result.iterations;
  state.counters["inliers"] = static_cast<double>(result.inliers.size());
}
BENCHMARK(BM_RansacPose)
    ->Args({300, 50, 0})
    ->Args({300, 50, 1})
    ->Args({300, 80, 0})
    ->Args({1000, 50, 0})
    ->Args({1000, 90, 0})
    ->Unit(benchmark::kMicrosecond);

// A work cell as a depth camera 1.2 m above it sees it: a 1.2 m x 0.8 m bench top, three boxes and a cylinder,
// sampled uniformly (about 4 points per cm^2), top and side faces only (the camera does not see below).
PointCloud work_cell(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0, 1);
  PointCloud cloud;
  auto face = [&](const Eigen::Vector3f& origin, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    const auto n = static_cast<int>(a.norm() * b.norm() * 40000.0f);
    for (int i = 0; i < n; ++i) cloud.push_back(origin + unit(rng) * a + unit(rng) * b);
  };
  auto box = [&](const Eigen::Vector3f& lo, const Eigen::Vector3f& size) {
    const Eigen::Vector3f x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z());
    face(lo + z, x, y);  // top
    face(lo, x, z);
    face(lo + y, x, z);
    face(lo, y, z);
    face(lo + x, y, z);
  };
  face({-0.6f, -0.4f, 0}, {1.2f, 0, 0}, {0, 0.8f, 0});
  box({-0.45f, -0.25f, 0}, {0.30f, 0.20f, 0.12f});
  box({0.10f, 0.05f, 0}, {0.15f, 0.25f, 0.20f});
  box({0.30f, -0.30f, 0}, {0.08f, 0.08f, 0.30f});
  const auto wall = static_cast<int>(2 * kPi * 0.06 * 0.25 * 40000.0);
  for (int i = 0; i < wall; ++i) {
    const float angle = static_cast<float>(2 * kPi) * unit(rng);
    cloud.push_back({-0.15f + 0.06f * std::cos(angle), 0.20f + 0.06f * std::sin(angle), 0.25f * unit(rng)});
  }
  return cloud;
}

// The camera, 1.2 m above the bench centre, in the bench frame.
const Eigen::Vector3f kWorkCellCamera(0, 0, 1.2f);
// A bump of the camera: 25 degrees and 30 cm.
const Eigen::Isometry3d kBump = make_pose_rpy(0.2, -0.3, 0.25, Eigen::Vector3d(0.2, -0.1, 0.2));

// Args of the work-cell benchmarks: voxel [mm], threads.
GlobalRegistrationOptions work_cell_options(const benchmark::State& state) {
  GlobalRegistrationOptions options;
  options.voxel_m = static_cast<float>(state.range(0)) / 1000.0f;
  const auto threads = static_cast<int>(state.range(1));
  options.num_threads = threads;
  options.source_viewpoint = kWorkCellCamera;
  options.target_viewpoint = (kBump * kWorkCellCamera.cast<double>()).cast<float>();
  return options;
}

// FPFH alone on the downsampled work cell (normals precomputed).
void BM_FpfhWorkCell(benchmark::State& state) {
  const GlobalRegistrationOptions options = work_cell_options(state);
  const FeatureCloud prepared = prepare_feature_cloud(work_cell(1), options.source_viewpoint, options);
  FpfhOptions fpfh;
  fpfh.radius_m = 5 * options.voxel_m;
  fpfh.max_neighbors = options.feature_max_neighbors;
  fpfh.num_threads = options.num_threads;
  for (auto _ : state) benchmark::DoNotOptimize(compute_fpfh(prepared.cloud, fpfh));
  state.counters["points"] = static_cast<double>(prepared.cloud.size());
}
BENCHMARK(BM_FpfhWorkCell)->Args({20, 1})->Args({20, 2})->Args({10, 1})->Args({10, 2})
    ->Unit(benchmark::kMillisecond);

// Mutual matching of the work cell's descriptors against its bumped copy's.
void BM_MatchFeaturesWorkCell(benchmark::State& state) {
  const GlobalRegistrationOptions options = work_cell_options(state);
  const FeatureCloud a = prepare_feature_cloud(work_cell(1), options.source_viewpoint, options);
  const FeatureCloud b = prepare_feature_cloud(transformed(work_cell(2), kBump), options.target_viewpoint, options);
  FeatureMatchOptions matching;
  matching.num_threads = options.num_threads;
  std::size_t count = 0;
  for (auto _ : state) {
    const auto matches = match_features(a.features, b.features, matching);
    count = matches.size();
    benchmark::DoNotOptimize(matches.data());
  }
  state.counters["points"] = static_cast<double>(a.cloud.size());
  state.counters["matches"] = static_cast<double>(count);
}
BENCHMARK(BM_MatchFeaturesWorkCell)->Args({20, 1})->Args({20, 2})->Args({10, 1})->Args({10, 2})
    ->Unit(benchmark::kMillisecond);

void report(benchmark::State& state, const GlobalRegistrationResult& r, const Eigen::Isometry3d& truth) {
  state.counters["success"] = r.success();
  state.counters["matches"] = static_cast<double>(r.num_matches);
  state.counters["inliers"] = static_cast<double>(r.num_inliers);
  state.counters["fitness"] = r.fitness;
  state.counters["rot_err_deg"] = rad_to_deg(rotation_distance_rad(r.T_target_source, truth));
  state.counters["trans_err_mm"] = 1000 * translation_distance_m(r.T_target_source, truth);
  state.counters["voxel_mm"] = 1000 * r.voxel_m;
}

// The whole pipeline (both clouds prepared every time) on the work cell and its bumped copy, seen with other
// samples.
void BM_GlobalRegistrationWorkCell(benchmark::State& state) {
  const PointCloud source = work_cell(1);
  const PointCloud target = transformed(work_cell(2), kBump);
  const GlobalRegistrationOptions options = work_cell_options(state);
  GlobalRegistrationResult result;
  for (auto _ : state) result = register_global(source, target, options);
  report(state, result, kBump);
  state.counters["points"] = static_cast<double>(source.size());
}
BENCHMARK(BM_GlobalRegistrationWorkCell)->Args({20, 1})->Args({20, 2})->Args({10, 1})
    ->Unit(benchmark::kMillisecond);

// Registration against a prepared reference (its descriptors computed once, as recal does with the calibration
// frame): only the current frame is prepared per call.
void BM_GlobalRegistrationWorkCellPreparedReference(benchmark::State& state) {
  const GlobalRegistrationOptions options = work_cell_options(state);
  const FeatureCloud reference = prepare_feature_cloud(work_cell(1), options.source_viewpoint, options);
  const PointCloud current = transformed(work_cell(2), kBump.inverse());
  GlobalRegistrationResult result;
  for (auto _ : state) {
    // The current frame's camera sits where the bump put it, seen from the reference frame's bench.
    const FeatureCloud prepared = prepare_feature_cloud(
        current, (kBump.inverse() * kWorkCellCamera.cast<double>()).cast<float>(), options);
    result = register_global(prepared, reference, options);
  }
  report(state, result, kBump);
}
BENCHMARK(BM_GlobalRegistrationWorkCellPreparedReference)->Args({20, 1})->Args({20, 2})
    ->Unit(benchmark::kMillisecond);

std::filesystem::path shared_data(const std::string& relative) {
  const char* env = std::getenv("RECAL_SHARED_DATA");
  return std::filesystem::path(env ? env : RECAL_SHARED_DATA_DEFAULT) / relative;
}

// Arg: every how many pixels. The sampling scale auto_voxel_m derives from a Kinect v2-sized frame of the box-scene
// work cell (tests/support/box_scenes.hpp: 2 x 2 m bench, panels, boxes; 1 mm noise) at full resolution (arg 1)
// or a quarter of it (arg 4), and what deriving it costs.
void BM_AutoVoxelKinectFrame(benchmark::State& state) {
  const int step = static_cast<int>(state.range(0));
  const PointCloud frame =
      testing::render(testing::work_cell_scene(), testing::pinhole_camera(step), testing::bench_camera(), 0.001);
  float voxel = 0;
  for (auto _ : state) benchmark::DoNotOptimize(voxel = auto_voxel_m(frame));
  state.counters["voxel_mm"] = 1000 * voxel;
  state.counters["points"] = static_cast<double>(frame.count_valid());
}
BENCHMARK(BM_AutoVoxelKinectFrame)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

// Args: threads, options (0: the scanner's viewpoint and a 6 mm scale; 1: the defaults, the scale derived from
// the clouds and the normals oriented consistently). bun0 -> bun4 (PCL test data), the whole pipeline.
void BM_GlobalRegistrationBunny(benchmark::State& state) {
  const auto file0 = shared_data("pcl_bunny/bun0.pcd"), file4 = shared_data("pcl_bunny/bun4.pcd");
  if (!std::filesystem::exists(file0) || !std::filesystem::exists(file4)) {
    state.SkipWithError("pcl_bunny not found (set RECAL_SHARED_DATA)");
    return;
  }
  const PointCloud bun0 = read_point_cloud(file0), bun4 = read_point_cloud(file4);
  GlobalRegistrationOptions options;
  if (state.range(1) == 0) {
    options.voxel_m = 0.006f;
    options.source_viewpoint = options.target_viewpoint = Eigen::Vector3f(0, 0, 1);
  }
  options.num_threads = static_cast<int>(state.range(0));
  Eigen::Matrix4d truth;
  truth << 0.825336, 0, -0.564642, 0.037267, 0, 1, 0, 0, 0.564642, 0, 0.825336, 0.038325, 0, 0, 0, 1;
  GlobalRegistrationResult result;
  for (auto _ : state) result = register_global(bun0, bun4, options);
  report(state, result, Eigen::Isometry3d(truth));
}
BENCHMARK(BM_GlobalRegistrationBunny)->Args({1, 0})->Args({2, 0})->Args({1, 1})->Unit(benchmark::kMillisecond);

// Arg: placement. bunny.pcd against itself turned 80 degrees about z and carried to 0, 2.6 m along x, 2.6 m along
// -z or (-1.5, 1.5, 1.5) m, with the default options. The errors are those of the coarse pose.
void BM_GlobalRegistrationBunnyPlaced(benchmark::State& state) {
  const auto file = shared_data("pcl_bunny/bunny.pcd");
  if (!std::filesystem::exists(file)) {
    state.SkipWithError("pcl_bunny not found (set RECAL_SHARED_DATA)");
    return;
  }
  const PointCloud bunny = read_point_cloud(file);
  const Eigen::Vector3d placements[] = {{0, 0, 0}, {2.6, 0, 0}, {0, 0, -2.6}, {-1.5, 1.5, 1.5}};
  const Eigen::Isometry3d T = Eigen::Translation3d(placements[state.range(0)]) *
                              make_pose(Eigen::Vector3d::UnitZ(), deg_to_rad(80.0), Eigen::Vector3d::Zero());
  const PointCloud target = transformed(bunny, T);
  GlobalRegistrationResult result;
  for (auto _ : state) result = register_global(bunny, target);
  report(state, result, T);
}
BENCHMARK(BM_GlobalRegistrationBunnyPlaced)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace recal

BENCHMARK_MAIN();
