// Throughput of recal's file codecs on Kinect v2-sized data: a 512x424 organized cloud (217,088 points with
// intensity) through PCD and PLY, and a 512x424 depth frame through 16-bit PNG. In memory, so the disk does not
// enter the numbers. Run: ./build/bench/bench_io_formats
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "recal/core/intrinsics.hpp"
#include "recal/io/image_io.hpp"
#include "recal/io/point_cloud_io.hpp"

namespace {

using namespace recal;

constexpr int kWidth = 512, kHeight = 424;

// A tilted plane 1 - 2 m away with 1 mm noise and 5% missing pixels, like a bench seen by a Kinect v2.
DepthImage kinect_depth() {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> drop(0.0, 1.0);
  DepthImage depth(kWidth, kHeight);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const double z_mm = 1000.0 + 2.0 * v + 0.5 * u + noise(rng);
      depth.at(u, v) = drop(rng) < 0.05 ? 0 : static_cast<std::uint16_t>(std::lround(z_mm));
    }
  }
  return depth;
}

PointCloud kinect_cloud() {
  const DepthImage depth = kinect_depth();
  const Intrinsics k = Intrinsics::kinect_v2();
  PointCloud cloud;
  cloud.width = kWidth;
  cloud.height = kHeight;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const double z = depth.at(u, v) * 0.001;
      const bool valid = depth.at(u, v) != 0;
      cloud.points.push_back(valid ? Eigen::Vector3f(static_cast<float>((u - k.cx) / k.fx * z),
                                                     static_cast<float>((v - k.cy) / k.fy * z), static_cast<float>(z))
                                   : Eigen::Vector3f(nan, nan, nan));
      cloud.valid.push_back(valid ? 1 : 0);
      cloud.intensities.push_back(static_cast<float>((u * 7 + v * 13) % 4000));
    }
  }
  return cloud;
}

const PointCloud& cloud() {
  static const PointCloud c = kinect_cloud();
  return c;
}

void set_counters(benchmark::State& state, std::size_t bytes) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(cloud().size()));
  state.counters["file_MB"] = static_cast<double>(bytes) / 1e6;
}

void BM_PcdWrite(benchmark::State& state) {
  const auto encoding = static_cast<PcdEncoding>(state.range(0));
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string s = format_pcd(cloud(), encoding);
    bytes = s.size();
    benchmark::DoNotOptimize(s.data());
  }
  set_counters(state, bytes);
  state.SetLabel(to_string(encoding));
}

void BM_PcdRead(benchmark::State& state) {
  const auto encoding = static_cast<PcdEncoding>(state.range(0));
  const std::string s = format_pcd(cloud(), encoding);
  for (auto _ : state) {
    const PointCloud c = parse_pcd(s, "bench");
    benchmark::DoNotOptimize(c.points.data());
  }
  set_counters(state, s.size());
  state.SetLabel(to_string(encoding));
}

void BM_PlyWrite(benchmark::State& state) {
  const auto encoding = static_cast<PlyEncoding>(state.range(0));
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string s = format_ply(cloud(), encoding);
    bytes = s.size();
    benchmark::DoNotOptimize(s.data());
  }
  set_counters(state, bytes);
  state.SetLabel(to_string(encoding));
}

void BM_PlyRead(benchmark::State& state) {
  const auto encoding = static_cast<PlyEncoding>(state.range(0));
  const std::string s = format_ply(cloud(), encoding);
  for (auto _ : state) {
    const PointCloud c = parse_ply(s, "bench");
    benchmark::DoNotOptimize(c.points.data());
  }
  set_counters(state, s.size());
  state.SetLabel(to_string(encoding));
}

void BM_DepthPngEncode(benchmark::State& state) {
  const DepthImage depth = kinect_depth();
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string s = encode_png16(depth);
    bytes = s.size();
    benchmark::DoNotOptimize(s.data());
  }
  state.counters["file_MB"] = static_cast<double>(bytes) / 1e6;
}

void BM_DepthPngDecode(benchmark::State& state) {
  const DepthImage depth = kinect_depth();
  const std::string s = encode_png16(depth);
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "recal_bench_depth.png";
  write_png16(file, depth);
  for (auto _ : state) {
    const auto image = read_png16(file);  // includes the structural check and the file read (page cache)
    benchmark::DoNotOptimize(image.pixels.data());
  }
  std::filesystem::remove(file);
  state.counters["file_MB"] = static_cast<double>(s.size()) / 1e6;
}

BENCHMARK(BM_PcdWrite)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PcdRead)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlyWrite)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlyRead)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DepthPngEncode)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DepthPngDecode)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
