// The main job's speed: end-to-end recalibration of one 512x424 frame pair (keypoints, dense registration,
// verdict; the reference model is built once, as at calibration time), each stage alone, and the bump monitor's
// per-frame check. Target (issue: the main job): <= 10 ms median single thread; monitor <= 0.5 ms per frame.
//
// How the cost grows with the sensor (BM_*Scaled/<width>/<height>): the shared Azure Kinect frame at 512x424 to
// 1280x1152 (scaled_frame.hpp), re-seen from the same 5 cm / 3 deg bump, with the pose's error beside the time.
// Targets (issue 22): the recalibration at 1280x1152 within 2x the 640x576 time, the error at every size within
// 10 % of the 640x576 one; the reference model in <= 150 ms at 640x576; the monitor <= 0.5 ms per frame.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "recal/pipeline/bump_monitor.hpp"
#include "recal/pipeline/depth_consistency.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/sim/scenario.hpp"
#include "scaled_frame.hpp"

namespace {

using namespace recal;

struct Fixture {
  sim::ScenarioResult scenario;
  std::shared_ptr<const ReferenceModel> reference;
};

const Fixture& fixture(const char* name, const char* variant) {
  static std::map<std::string, std::unique_ptr<Fixture>> cache;
  const std::string key = std::string(name) + "/" + variant;
  auto& slot = cache[key];
  if (!slot) {
    slot = std::make_unique<Fixture>();
    slot->scenario = sim::make_scenario(name, variant, 3);
    slot->reference = std::make_shared<const ReferenceModel>(
        slot->scenario.reference.calibration, std::vector<Frame>{slot->scenario.reference.frames[0].frame},
        ReferenceOptions{});
  }
  return *slot;
}

void recalibrate(benchmark::State& state, const char* name, const char* variant, bool keypoints) {
  const Fixture& f = fixture(name, variant);
  RecalibrationOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  // OpenCV's own pool (CLAHE, blurs) gets the same number of threads, so "1" is one thread throughout.
  cv::setNumThreads(options.num_threads);
  options.use_keypoints = keypoints;
  const Recalibrator recalibrator(f.reference, options);
  RecalibrationResult r;
  for (auto _ : state) {
    r = recalibrator.recalibrate(f.scenario.current.frames[0].frame);
    benchmark::DoNotOptimize(r.T_reference_current);
  }
  state.counters["accepted"] = r.accepted;
  state.counters["prepare_ms"] = r.timings.prepare_ms;
  state.counters["coarse_ms"] = r.timings.coarse_ms;
  state.counters["mode_ms"] = r.timings.mode_ms;
  state.counters["fine_ms"] = r.timings.fine_ms;
  state.counters["verdict_ms"] = r.timings.verdict_ms;
  state.counters["iterations"] = r.fine.iterations;
  state.counters["error_mm"] = 1e3 * translation_distance_m(r.T_reference_current, f.scenario.T_reference_current);
}

void BM_RecalibrateCameraBump10cm(benchmark::State& state) { recalibrate(state, "camera-bump", "x10", true); }
void BM_RecalibrateBenchShift(benchmark::State& state) { recalibrate(state, "bench-shift", "", true); }
void BM_RecalibrateSmallBumpNoKeypoints(benchmark::State& state) {
  recalibrate(state, "camera-bump", "tx=0.003,rz_deg=0.2", false);
}

void BM_MonitorFrame(benchmark::State& state) {
  const Fixture& f = fixture("people", "");
  BumpMonitor monitor(f.reference);
  for (auto _ : state) {
    MonitorObservation o = monitor.observe(f.scenario.current.frames[0].frame);
    benchmark::DoNotOptimize(o.moved);
  }
  state.counters["samples"] = static_cast<double>(monitor.samples());
}

// The verdict's depth comparison alone (three calls per recalibration: twice at stride 4 for the mode choice, once
// at stride 2 for the verdict), on the 10 cm bump frame pair at its true pose, Kinect v2 distortion, people in it.
void BM_CompareWithReference(benchmark::State& state) {
  const Fixture& f = fixture("camera-bump", "x10");
  PointCloud current;
  f.reference->backprojector().backproject(f.scenario.current.frames[0].frame.depth, current);
  ConsistencyOptions options;
  options.noise = f.reference->calibration().depth_noise;
  options.stride = static_cast<int>(state.range(0));
  ConsistencyCounts c;
  for (auto _ : state) {
    c = compare_with_reference(current, f.scenario.T_reference_current, f.reference->cloud(),
                               f.reference->calibration().camera, options);
    benchmark::DoNotOptimize(c.consistent);
  }
  const auto points = static_cast<double>(c.compared + c.outside);
  state.counters["points"] = points;
  state.counters["ns_per_point"] =
      benchmark::Counter(points, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["agreement"] = c.agreement();
}

// One size of the shared Azure Kinect frame, its re-seen bumped frame with several independent noise draws, and the
// model built from it (on first use: BM_ReferenceModelScaled runs first, while no model of that camera lives, so
// each of its builds pays for the camera's ray table as a fresh process does); null when the shared data is
// missing (the benchmark then says so and skips).
struct ScaledFixture {
  bench::ScaledPair pair;      // the current frame of seed 1
  std::vector<Frame> currents;  // seeds 1..kScaledSeeds, for the pose's error
  mutable std::shared_ptr<const ReferenceModel> reference;
  const std::shared_ptr<const ReferenceModel>& model() const {
    if (!reference) {
      reference = std::make_shared<const ReferenceModel>(
          pair.reference.calibration, std::vector<Frame>{pair.reference.frame}, ReferenceOptions{});
    }
    return reference;
  }
};
constexpr int kScaledSeeds = 4;

const ScaledFixture* scaled_fixture(int width, int height) {
  static const std::optional<bench::AzureFrame> azure = bench::read_azure_frame();
  static std::map<std::pair<int, int>, std::unique_ptr<ScaledFixture>> cache;
  if (!azure) return nullptr;
  auto& slot = cache[{width, height}];
  if (!slot) {
    slot = std::make_unique<ScaledFixture>();
    slot->pair = bench::scaled_pair(*azure, width, height);
    for (int seed = 1; seed <= kScaledSeeds; ++seed) {
      slot->currents.push_back(bench::scaled_pair(*azure, width, height, static_cast<std::uint64_t>(seed)).current);
    }
  }
  return slot.get();
}

void BM_RecalibrateScaled(benchmark::State& state) {
  cv::setNumThreads(1);
  const ScaledFixture* f = scaled_fixture(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!f) return state.SkipWithError("azure_kinect_pyk4a_recording not found (set RECAL_SHARED_DATA)");
  const Recalibrator recalibrator(f->model());
  RecalibrationResult r;
  for (auto _ : state) {
    r = recalibrator.recalibrate(f->pair.current);
    benchmark::DoNotOptimize(r.T_reference_current);
  }
  state.counters["prepare_ms"] = r.timings.prepare_ms;
  state.counters["coarse_ms"] = r.timings.coarse_ms;
  state.counters["fine_ms"] = r.timings.fine_ms;
  state.counters["verdict_ms"] = r.timings.verdict_ms;
  state.counters["pixels"] = static_cast<double>(f->pair.current.depth.size());
  // The pose's error against the exact bump, RMS over independent noise draws of the current frame (one draw's
  // error is itself noise), and the verdict's own 95 % bound beside it (its mean).
  double sum_sq_mm = 0, sum_sq_deg = 0, bound_mm = 0, accepted = 0;
  for (const Frame& current : f->currents) {
    const RecalibrationResult seed = recalibrator.recalibrate(current);
    const double t_mm = 1e3 * translation_distance_m(seed.T_reference_current, f->pair.T_reference_current);
    const double r_deg = rad_to_deg(rotation_angle_rad(seed.T_reference_current.inverse() * f->pair.T_reference_current));
    sum_sq_mm += t_mm * t_mm;
    sum_sq_deg += r_deg * r_deg;
    bound_mm += 1e3 * seed.translation_bound_m / kScaledSeeds;
    accepted += seed.accepted;
  }
  state.counters["accepted"] = accepted;
  state.counters["error_mm"] = std::sqrt(sum_sq_mm / kScaledSeeds);
  state.counters["error_deg"] = std::sqrt(sum_sq_deg / kScaledSeeds);
  state.counters["bound_mm"] = bound_mm;
}

void BM_ReferenceModelScaled(benchmark::State& state) {
  cv::setNumThreads(1);
  const ScaledFixture* f = scaled_fixture(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!f) return state.SkipWithError("azure_kinect_pyk4a_recording not found (set RECAL_SHARED_DATA)");
  const std::vector<Frame> frames = {f->pair.reference.frame};
  for (auto _ : state) {
    const ReferenceModel model(f->pair.reference.calibration, frames, ReferenceOptions{});
    benchmark::DoNotOptimize(model.median_depth_m());
  }
  state.counters["pixels"] = static_cast<double>(f->pair.current.depth.size());
}

void BM_MonitorScaled(benchmark::State& state) {
  const ScaledFixture* f = scaled_fixture(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!f) return state.SkipWithError("azure_kinect_pyk4a_recording not found (set RECAL_SHARED_DATA)");
  BumpMonitor monitor(f->model());
  MonitorObservation o;
  for (auto _ : state) {
    o = monitor.observe(f->pair.current);
    benchmark::DoNotOptimize(o.moved);
  }
  state.counters["moved"] = o.moved;
  state.counters["samples"] = static_cast<double>(monitor.samples());
}

// The sensors integrators buy: Kinect v2, Azure Kinect NFOV (the recording's own size), Azure / Femto WFOV,
// RealSense, and 4x the recording's pixels.
void scaled_sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"w", "h"});
  for (const auto& [w, h] : {std::pair{512, 424}, {640, 576}, {1024, 1024}, {1280, 720}, {1280, 1152}}) b->Args({w, h});
}

BENCHMARK(BM_ReferenceModelScaled)->Apply(scaled_sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RecalibrateScaled)->Apply(scaled_sizes)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MonitorScaled)->Apply(scaled_sizes)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CompareWithReference)->Arg(2)->Arg(4)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RecalibrateCameraBump10cm)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RecalibrateBenchShift)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RecalibrateSmallBumpNoKeypoints)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MonitorFrame)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
