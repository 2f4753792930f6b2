// Registration engine benchmarks (Google Benchmark). Times one iteration of the loop (associate + linearise +
// update) on synthetic work-cell frame pairs, so the numbers do not depend on how many iterations a case needs.
//
//   build/bench/bench_registration --benchmark_counters_tabular=true
//
// Counters: ns_per_point = time per source point per iteration (CPU time for one thread, wall time for two);
// peak_rss_MB (Memory benchmark) = the process's peak resident set after registering a full 512 x 424 frame pair,
// which includes the two rendered input clouds.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <memory>

#include "support/box_scenes.hpp"
#include "recal/registration/engine/kd_tree_associator.hpp"
#include "recal/registration/engine/plane_to_plane.hpp"
#include "recal/registration/engine/point_to_plane.hpp"
#include "recal/registration/engine/projective_associator.hpp"
#include "recal/registration/registration.hpp"
#include "recal/registration/engine/registration_loop.hpp"

namespace recal {
namespace {

struct FramePair {
  PointCloud source, target;
  Intrinsics K;
  Eigen::Isometry3d truth;
};

// A full Kinect v2 sized pair (217k pixels), 1 mm depth noise, the second view moved by 1.5 cm and 1.5 degrees:
// through an ideal pinhole, or (distorted) through the Kinect v2's Brown-Conrady lens model as a real frame pair is.
FramePair render_pair(bool distorted) {
  FramePair f;
  f.K = testing::pinhole_camera(1);
  if (distorted) f.K.distortion = Intrinsics::kinect_v2().distortion;
  f.truth = make_pose_rpy(deg_to_rad(1.0), deg_to_rad(-0.8), deg_to_rad(1.5), Eigen::Vector3d(0.015, -0.01, 0.01));
  f.target = testing::render(testing::work_cell_scene(), f.K, testing::bench_camera(), 0.001, 1);
  f.source = testing::render(testing::work_cell_scene(), f.K, testing::bench_camera() * f.truth, 0.001, 2);
  return f;
}
const FramePair& frame_pair() {
  static const FramePair pair = render_pair(false);
  return pair;
}
const FramePair& distorted_frame_pair() {
  static const FramePair pair = render_pair(true);
  return pair;
}

// One loop iteration with the given pieces, at a pose near the solution. `swing` != identity: successive iterations
// alternate between the pose and the pose moved by `swing`, as a run does between its last iterations (kd-tree
// association reuses the previous search where the move allows; at one fixed pose it would reuse everything).
void time_iterations(benchmark::State& state, const RegistrationProblem& problem, const Associator& associator,
                     const ResidualModel& model, int threads,
                     const Eigen::Isometry3d& swing = Eigen::Isometry3d::Identity()) {
  const Eigen::Isometry3d poses[2] = {problem.to_centred(frame_pair().truth),
                                      problem.to_centred(frame_pair().truth * swing)};
  Correspondences pairs;
  LinearSystem system;
  const std::vector<double> no_weights;
  Eigen::Isometry3d next;
  std::size_t k = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d& T = poses[k++ % 2];
    associator.associate(T, threads, pairs);
    model.linearise(problem, T, pairs, no_weights, threads, system);
    model.update(problem, T, system, pairs, no_weights, threads, next);
    benchmark::DoNotOptimize(next);
  }
  state.counters["points"] = static_cast<double>(problem.source().size());
  // Inverted rate of (points x 1e-9) per iteration = nanoseconds per point per iteration.
  state.counters["ns_per_point"] =
      benchmark::Counter(static_cast<double>(problem.source().size()) * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// Point-to-plane with projective association on a frame pair: the target's pixel grid, pairs gated at 5 cm.
ProblemAttributes grid_attributes(const ResidualModel& model) {
  ProblemAttributes attributes = model.attributes();
  attributes.target_grid = true;
  return attributes;
}
ProjectiveAssociationOptions gate_5cm(const Intrinsics& K) {
  ProjectiveAssociationOptions options;
  options.intrinsics = K;
  options.max_distance_m = 0.05;
  return options;
}
struct ProjectiveProblem {
  explicit ProjectiveProblem(const FramePair& f)
      : problem(f.source, f.target, grid_attributes(model)), associator(problem, gate_5cm(f.K)) {}
  const PointToPlaneModel model;
  const RegistrationProblem problem;
  const ProjectiveAssociator associator;
};

void BM_ProjectivePointToPlane(benchmark::State& state) {
  const ProjectiveProblem p(state.range(1) != 0 ? distorted_frame_pair() : frame_pair());
  const auto& [model, problem, associator] = p;
  time_iterations(state, problem, associator, model, static_cast<int>(state.range(0)));  // same truth for both pairs
}
BENCHMARK(BM_ProjectivePointToPlane)->ArgNames({"threads", "distorted"})->Args({1, 0})->Args({1, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ProjectivePointToPlane)->ArgNames({"threads", "distorted"})->Args({2, 0})->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The two halves of that iteration on their own: the projective association (project, read the pixel, gate) and the
// point-to-plane linearisation (normal equations over the pairs it found); same pairs, same pose.
void BM_ProjectiveStage(benchmark::State& state) {
  const ProjectiveProblem p(state.range(1) != 0 ? distorted_frame_pair() : frame_pair());
  const auto& [model, problem, associator] = p;
  const Eigen::Isometry3d T = problem.to_centred(frame_pair().truth);
  Correspondences pairs;
  LinearSystem system;
  const std::vector<double> no_weights;
  const int threads = static_cast<int>(state.range(2));
  associator.associate(T, 1, pairs);
  for (auto _ : state) {
    if (state.range(0) == 0) {
      associator.associate(T, threads, pairs);
      benchmark::DoNotOptimize(pairs.target.data());
    } else {
      model.linearise(problem, T, pairs, no_weights, threads, system);
      benchmark::DoNotOptimize(system.H);
    }
  }
}
BENCHMARK(BM_ProjectiveStage)->ArgNames({"linearise", "distorted", "threads"})->Args({0, 0, 1})->Args({0, 1, 1})
    ->Args({1, 1, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ProjectiveStage)->ArgNames({"linearise", "distorted", "threads"})->Args({0, 1, 2})->Args({1, 1, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole loop (10 iterations and the final evaluation) on the projective pair, plain and with an adaptive Tukey
// kernel (residual sizes, scale, weights and the weighted kernel added to each iteration); counters per iteration.
void BM_ProjectiveLoop(benchmark::State& state) {
  const FramePair& f = frame_pair();
  const ProjectiveProblem p(f);
  const auto& [model, problem, associator] = p;
  const TukeyKernel tukey;
  RegistrationPieces pieces;
  pieces.associator = &associator;
  pieces.model = &model;
  if (state.range(0) == 1) {
    pieces.kernel = &tukey;
    pieces.kernel_scale.adaptive = true;
  }
  LoopSettings settings;
  settings.criteria.max_iterations = 10;
  settings.criteria.translation_epsilon_m.reset();
  settings.criteria.rotation_epsilon_deg.reset();
  for (auto _ : state) {
    const RegistrationResult result = run_registration_loop(problem, pieces, f.truth, settings);
    benchmark::DoNotOptimize(result.T_target_source);
  }
  state.counters["ms_per_iteration"] =
      benchmark::Counter(11 * 1e3, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ProjectiveLoop)->Arg(0)->Arg(1)->ArgName("tukey")->Unit(benchmark::kMillisecond);

// What a coarse-to-fine run builds from the current frame before its iterations: the source of every level of the
// recalibrator's schedule (pyramid steps 8, 4, 2 of the 512 x 424 frame), each laid out as the loop's float
// arrays, centred; as register_clouds does, the frame is subsampled once (step 2) and the coarser levels from that.
void BM_SourceLevels(benchmark::State& state) {
  const FramePair& f = frame_pair();
  const PointToPlaneModel model;
  ProblemAttributes attributes = model.attributes();
  attributes.target_grid = true;
  const std::shared_ptr<const RegistrationCloud> target = RegistrationProblem::make_target(f.target, attributes);
  std::size_t points = 0;
  auto build = [&](const PointCloud& level) {
    const RegistrationProblem problem(level, target, attributes);
    points += problem.source().size();
    benchmark::DoNotOptimize(problem.length_scale_m());
  };
  for (auto _ : state) {
    points = 0;
    const PointCloud finest = subsample_grid(f.source, 2);
    build(subsample_grid(finest, 4));
    build(subsample_grid(finest, 2));
    build(finest);
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_SourceLevels)->Unit(benchmark::kMicrosecond);

// kd-tree association with `Model` on the pair as unorganized clouds. Arguments: threads, swing [micrometres]
// between successive iterations (with a rotation of 1.25e-5 degrees per micrometre): 5000 (5 mm, 0.06 degrees)
// leaves nothing to reuse, every element searches the tree; 40 (0.0005 degrees) is the 2-cycle seen near the optimum
// of point-to-plane runs, where the reuse test holds for most elements.
template <class Model>
void BM_KdTree(benchmark::State& state) {
  const FramePair& f = frame_pair();
  const PointCloud source = drop_invalid(f.source), target = drop_invalid(f.target);
  const Model model;
  const RegistrationProblem problem(source, target, model.attributes());
  const KdTreeAssociator associator(problem, {0.05, false});
  const double swing_m = static_cast<double>(state.range(1)) * 1e-6;
  const Eigen::Isometry3d swing = make_pose(Eigen::Vector3d(1, -2, 1).normalized(), deg_to_rad(swing_m * 12.5),
                                            Eigen::Vector3d(1, 1, 1).normalized() * swing_m);
  time_iterations(state, problem, associator, model, static_cast<int>(state.range(0)), swing);
}
BENCHMARK(BM_KdTree<PointToPlaneModel>)->Name("BM_KdTreePointToPlane")->ArgNames({"threads", "swing_um"})
    ->Args({1, 5000})->Args({1, 40})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KdTree<PointToPlaneModel>)->Name("BM_KdTreePointToPlane")->ArgNames({"threads", "swing_um"})
    ->Args({2, 5000})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_KdTree<PlaneToPlaneModel>)->Name("BM_KdTreeGicp")->ArgNames({"threads", "swing_um"})
    ->Args({1, 5000})->Args({1, 40})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KdTree<PlaneToPlaneModel>)->Name("BM_KdTreeGicp")->ArgNames({"threads", "swing_um"})
    ->Args({2, 5000})->Unit(benchmark::kMillisecond)->UseRealTime();

// Whole registrations, and the process's peak resident memory after them.
void time_registrations(benchmark::State& state, const PointCloud& source, const PointCloud& target,
                        const RegistrationSettings& settings) {
  int iterations = 0;
  for (auto _ : state) {
    const RegistrationResult result = register_clouds(source, target, settings);
    iterations = result.iterations;
    benchmark::DoNotOptimize(result.T_target_source);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["iterations"] = iterations;
  state.counters["peak_rss_MB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
}

// Projective point-to-plane on the full frame pair.
void BM_ProjectiveRegistrationMemory(benchmark::State& state) {
  const FramePair& f = frame_pair();
  RegistrationSettings settings;
  settings.method = RegistrationMethod::kNicp;
  settings.association = AssociationKind::kProjective;
  settings.target_intrinsics = f.K;
  settings.max_correspondence_distance_m = 0.05;
  time_registrations(state, f.source, f.target, settings);
}
BENCHMARK(BM_ProjectiveRegistrationMemory)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// GICP with kd-tree association of the pair as unorganized clouds (normals, covariances and both trees included).
// Run it alone (--benchmark_filter=GicpRegistrationMemory) for a peak that belongs to it.
void BM_KdTreeGicpRegistrationMemory(benchmark::State& state) {
  const FramePair& f = frame_pair();
  RegistrationSettings settings;
  settings.method = RegistrationMethod::kGicp;
  settings.max_correspondence_distance_m = 0.05;
  time_registrations(state, drop_invalid(f.source), drop_invalid(f.target), settings);
}
BENCHMARK(BM_KdTreeGicpRegistrationMemory)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace recal

BENCHMARK_MAIN();
