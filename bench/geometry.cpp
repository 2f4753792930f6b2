// Geometry micro-benchmarks on a Kinect-v2-like 512x424 frame (bench/kinect_scene.hpp): backprojection, normals
// and covariances (organized window and k-NN), filters.
// Run: build/bench/bench_geometry [--benchmark_out=geometry.csv --benchmark_out_format=csv]
// Thread counts are the benchmark argument where one applies.

#include <benchmark/benchmark.h>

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
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["valid"] = static_cast<double>(cloud.count_valid());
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
  state.counters["points"] = static_cast<double>(cloud.count_valid());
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

}  // namespace
}  // namespace recal

BENCHMARK_MAIN();
