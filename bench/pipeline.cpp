// The main job's speed: end-to-end recalibration of one 512x424 frame pair (keypoints, dense registration,
// verdict; the reference model is built once, as at calibration time), each stage alone, and the bump monitor's
// per-frame check. Target (issue: the main job): <= 10 ms median single thread; monitor <= 0.5 ms per frame.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <map>
#include <memory>
#include <string>

#include "recal/pipeline/bump_monitor.hpp"
#include "recal/pipeline/depth_consistency.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/sim/scenario.hpp"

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

BENCHMARK(BM_CompareWithReference)->Arg(2)->Arg(4)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RecalibrateCameraBump10cm)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RecalibrateBenchShift)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RecalibrateSmallBumpNoKeypoints)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MonitorFrame)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
