// kd-tree micro-benchmarks on the 217k-point Kinect-v2-like frame (bench/kinect_scene.hpp): build, and one query per
// point of a second noisy frame of the same scene (the registration's access pattern), for 1 and 2 threads.
// Run: build/bench/bench_search [--benchmark_out=search.csv --benchmark_out_format=csv]

#include <benchmark/benchmark.h>
#include <omp.h>

#include <string>

#include "kinect_scene.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/search/kd_tree.hpp"

namespace recal {
namespace {

PointCloud scene_cloud(unsigned seed) {
  const bench::KinectScene scene = bench::make_kinect_scene(seed);
  PointCloud organized;
  Backprojector(scene.calibration).backproject(scene.depth, organized);
  return drop_invalid(organized);
}

const PointCloud& target() {
  static const PointCloud cloud = scene_cloud(7);
  return cloud;
}

const PointCloud& queries() {
  static const PointCloud cloud = scene_cloud(8);
  return cloud;
}

const KdTree& tree() {
  static const KdTree t(target());
  return t;
}

void BM_KdTreeBuild(benchmark::State& state) {
  for (auto _ : state) {
    KdTree t(target(), static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(t.size());
  }
  state.SetLabel(std::to_string(target().size()) + " points");
}
BENCHMARK(BM_KdTreeBuild)->Arg(8)->Arg(12)->Arg(20)->Unit(benchmark::kMillisecond);

// Runs query(i, buffer) for every query point on `threads` threads; reports queries per second.
template <class Query>
void run_queries(benchmark::State& state, int threads, Query query) {
  const auto n = static_cast<std::ptrdiff_t>(queries().size());
  const KdTree& t = tree();
  for (auto _ : state) {
    std::size_t found = 0;
#pragma omp parallel num_threads(threads) reduction(+ : found)
    {
      std::vector<Neighbor> buffer;
#pragma omp for schedule(static)
      for (std::ptrdiff_t i = 0; i < n; ++i) found += query(t, queries().points[static_cast<std::size_t>(i)], buffer);
    }
    benchmark::DoNotOptimize(found);
  }
  state.SetItemsProcessed(state.iterations() * n);
}

void BM_KdTreeNearest(benchmark::State& state) {
  run_queries(state, static_cast<int>(state.range(0)), [](const KdTree& t, const Eigen::Vector3f& q, auto&) {
    Neighbor nb;
    return static_cast<std::size_t>(t.nearest(q, nb, 0.05f * 0.05f));
  });
}
BENCHMARK(BM_KdTreeNearest)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_KdTreeKnn(benchmark::State& state) {
  const auto k = static_cast<std::size_t>(state.range(0));
  run_queries(state, static_cast<int>(state.range(1)),
              [k](const KdTree& t, const Eigen::Vector3f& q, std::vector<Neighbor>& out) { return t.knn(q, k, out); });
}
BENCHMARK(BM_KdTreeKnn)
    ->Args({5, 1})
    ->Args({20, 1})
    ->Args({20, 2})
    ->Args({100, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_KdTreeRadius(benchmark::State& state) {
  const float radius = static_cast<float>(state.range(0)) * 1e-3f;
  run_queries(state, static_cast<int>(state.range(1)),
              [radius](const KdTree& t, const Eigen::Vector3f& q, std::vector<Neighbor>& out) {
                return t.radius(q, radius, out, false);
              });
}
BENCHMARK(BM_KdTreeRadius)->Args({10, 1})->Args({20, 1})->Args({20, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace recal

BENCHMARK_MAIN();
