// Global registration micro-benchmarks: RANSAC on putative matches, FPFH, mutual feature matching and the whole
// coarse pipeline on the PCL bunny.
//
//   build/bench/bench_global_registration [--benchmark_filter=Ransac]
//
// Real-data benchmarks skip (with a message) when ../shared/data is missing; RECAL_SHARED_DATA overrides.

#include <benchmark/benchmark.h>

#include <random>

#include "recal/core/pose.hpp"
#include "recal/registration/ransac.hpp"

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

// Args: number of matches, outlier percentage.
void BM_RansacPose(benchmark::State& state) {
  std::vector<Eigen::Vector3d> source, target;
  make_matches(static_cast<std::size_t>(state.range(0)), static_cast<double>(state.range(1)) / 100.0, source,
               target);
  RansacOptions options;
  options.inlier_threshold_m = 0.01;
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
BENCHMARK(BM_RansacPose)->Args({300, 50})->Args({300, 80})->Args({1000, 50})->Args({1000, 90})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace recal

BENCHMARK_MAIN();
