// Render time of the Kinect v2 simulator: one 512x424 frame (depth + IR + people mask) of each built-in cell,
// single-threaded and with 2 threads; and one full scenario (reference + current frame).
#include <benchmark/benchmark.h>

#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/person.hpp"
#include "recal/sim/renderer.hpp"
#include "recal/sim/scenario.hpp"

namespace {

using namespace recal::sim;

void render_cell(benchmark::State& state, const char* cell, bool people) {
  const Scene scene = builtin_scene(cell);
  SceneState scene_state;
  if (people) {
    for (std::size_t i = 0; i < scene.people.size(); ++i) {
      scene_state.people.push_back(pose_person(scene.people[i], scene.bench, scene_state.T_room_bench, 1,
                                               static_cast<int>(i), 0));
    }
  }
  const SceneSnapshot snap = snapshot(scene, scene_state);
  const Renderer renderer(recal::Intrinsics::kinect_v2(), scene.sensor);
  RenderOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  std::uint64_t key = 0;
  for (auto _ : state) {
    options.frame_key = key++;
    RenderResult r = renderer.render(snap, scene.T_world_camera, options);
    benchmark::DoNotOptimize(r.frame.depth.pixels.data());
  }
  state.counters["primitives"] = static_cast<double>(snap.primitives.size());
  state.counters["pixels_per_s"] = benchmark::Counter(512.0 * 424.0, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_RenderEmptyTableWithPeople(benchmark::State& state) { render_cell(state, "empty-table", true); }
void BM_RenderFilledBench(benchmark::State& state) { render_cell(state, "filled-bench", false); }
void BM_RenderFilledBenchWithPeople(benchmark::State& state) { render_cell(state, "filled-bench", true); }
void BM_RenderClutteredBench(benchmark::State& state) { render_cell(state, "cluttered-bench", false); }

void BM_ScenarioKeypointsX(benchmark::State& state) {
  const ScenarioSpec spec = scenario_spec("keypoints-x", "10", 1);
  const Scene scene = builtin_scene(spec.scene);
  SimulationOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    ScenarioResult r = run_scenario(scene, spec, options);
    benchmark::DoNotOptimize(r.current.frames.data());
  }
}

BENCHMARK(BM_RenderEmptyTableWithPeople)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderFilledBench)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderFilledBenchWithPeople)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderClutteredBench)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScenarioKeypointsX)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
