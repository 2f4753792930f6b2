// Geometry micro-benchmarks on a Kinect-v2-like 512x424 frame (bench/kinect_scene.hpp): backprojection, normals
// and covariances (organized window and k-NN), filters.
// Run: build/bench/bench_geometry [--benchmark_out=geometry.csv --benchmark_out_format=csv]
// Thread counts are the benchmark argument where one applies. Sizes go into the label (CSV-safe: the CSV reporter
// needs the same user counters in every run).

#include <benchmark/benchmark.h>

#include <string>

#include "kinect_scene.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/geometry/filters.hpp"
#include "recal/geometry/normals.hpp"

namespace recal {
namespace {

const bench::KinectScene& scene() {
  static const bench::KinectScene s = bench::make_kinect_scene();
  return s;
}

const PointCloud& organized_cloud() {
  static const PointCloud cloud = [] {
    PointCloud c;
    Backprojector(scene().calibration).backproject(scene().depth, c, &scene().ir);
    return c;
  }();
  return cloud;
}

const PointCloud& unorganized_cloud() {
  static const PointCloud cloud = drop_invalid(organized_cloud());
  return cloud;
}

void BM_Backproject(benchmark::State& state) {
  const Backprojector backprojector(scene().calibration);
  PointCloud cloud;
  backprojector.backproject(scene().depth, cloud, &scene().ir);  // first call sizes the storage
  for (auto _ : state) {
    backprojector.backproject(scene().depth, cloud, &scene().ir);
    benchmark::DoNotOptimize(cloud.points.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::to_string(cloud.size()) + " pixels, " + std::to_string(cloud.count_valid()) + " valid");
}
BENCHMARK(BM_Backproject)->Unit(benchmark::kMicrosecond);

void BM_BackprojectNoIr(benchmark::State& state) {
  const Backprojector backprojector(scene().calibration);
  PointCloud cloud;
  backprojector.backproject(scene().depth, cloud);
  for (auto _ : state) {
    backprojector.backproject(scene().depth, cloud);
    benchmark::DoNotOptimize(cloud.points.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_BackprojectNoIr)->Unit(benchmark::kMicrosecond);

void BM_BackprojectWorld(benchmark::State& state) {
  const Backprojector backprojector(scene().calibration);
  PointCloud cloud;
  backprojector.backproject(scene().depth, scene().calibration.T_world_camera, cloud, &scene().ir);
  for (auto _ : state) {
    backprojector.backproject(scene().depth, scene().calibration.T_world_camera, cloud, &scene().ir);
    benchmark::DoNotOptimize(cloud.points.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_BackprojectWorld)->Unit(benchmark::kMicrosecond);

// Normals or covariances of `input` (organized: window PCA; unorganized: k-NN PCA including the kd-tree build),
// on state.range(0) threads.
void BM_Normals(benchmark::State& state, const PointCloud& (*input)()) {
  PointCloud cloud = input();
  NormalOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    estimate_normals(cloud, options);
    benchmark::DoNotOptimize(cloud.normals.data());
  }
  state.SetLabel(std::to_string(cloud.count_valid()) + " points");
}
BENCHMARK_CAPTURE(BM_Normals, organized, organized_cloud)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Normals, knn, unorganized_cloud)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Covariances(benchmark::State& state, const PointCloud& (*input)()) {
  PointCloud cloud = input();
  CovarianceOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    cloud.normals.clear();  // so that each run also fills the normals, as a fresh frame would
    estimate_covariances(cloud, options);
    benchmark::DoNotOptimize(cloud.covariances.data());
  }
}
BENCHMARK_CAPTURE(BM_Covariances, organized, organized_cloud)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Covariances, knn, unorganized_cloud)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Voxel grid on the 217k-point frame; argument: voxel edge [mm].
void BM_VoxelGrid(benchmark::State& state) {
  const PointCloud& cloud = unorganized_cloud();
  const float voxel_m = static_cast<float>(state.range(0)) * 1e-3f;
  std::size_t voxels = 0;
  for (auto _ : state) {
    const PointCloud out = voxel_grid(cloud, voxel_m);
    voxels = out.size();
    benchmark::DoNotOptimize(out.points.data());
  }
  state.SetLabel(std::to_string(cloud.size()) + " points -> " + std::to_string(voxels) + " voxels");
}
BENCHMARK(BM_VoxelGrid)->Arg(5)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);

// The same on the organized frame straight from backprojection (invalid pixels skipped, intensities averaged).
void BM_VoxelGridOrganized(benchmark::State& state) {
  const PointCloud& cloud = organized_cloud();
  for (auto _ : state) {
    const PointCloud out = voxel_grid(cloud, 0.01f);
    benchmark::DoNotOptimize(out.points.data());
  }
}
BENCHMARK(BM_VoxelGridOrganized)->Unit(benchmark::kMillisecond);

void BM_CropBoxWorkspace(benchmark::State& state) {
  const Calibration& calibration = scene().calibration;
  for (auto _ : state) {
    const PointCloud out = crop_box(organized_cloud(), *calibration.workspace_world, calibration.T_world_camera);
    benchmark::DoNotOptimize(out.points.data());
  }
}
BENCHMARK(BM_CropBoxWorkspace)->Unit(benchmark::kMillisecond);

void BM_StatisticalOutlierRemoval(benchmark::State& state) {
  for (auto _ : state) {
    const PointCloud out = statistical_outlier_removal(unorganized_cloud(), 20, 1.0f, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(out.points.data());
  }
}
BENCHMARK(BM_StatisticalOutlierRemoval)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RadiusOutlierRemoval(benchmark::State& state) {
  for (auto _ : state) {
    const PointCloud out = radius_outlier_removal(unorganized_cloud(), 0.01f, 5, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(out.points.data());
  }
}
BENCHMARK(BM_RadiusOutlierRemoval)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MedianFilterDepth(benchmark::State& state) {
  for (auto _ : state) {
    const DepthImage out = median_filter_depth(scene().depth, scene().calibration);
    benchmark::DoNotOptimize(out.pixels.data());
  }
}
BENCHMARK(BM_MedianFilterDepth)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace recal

BENCHMARK_MAIN();
