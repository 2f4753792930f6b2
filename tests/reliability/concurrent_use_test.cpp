// The same work on 4 threads at once over shared read-only objects gives bit for bit the results of a serial run
// (docs/RELIABILITY.md lists the objects and their contracts). scripts/tsan.sh runs this under ThreadSanitizer.
//
// Shared, built once and only read by the threads: a RecordingReader, a Backprojector, a KdTree, a FeatureIndex,
// the bunny cloud with normals (a registration target), the RANSAC correspondences, a CalibrationStore, and a
// ReferenceModel with its Recalibrator. Each thread owns its outputs.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <random>
#include <set>
#include <thread>

#include "geometry/synthetic_scenes.hpp"
#include "recal/core/pose.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/geometry/filters.hpp"
#include "recal/geometry/normals.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "recal/io/recording.hpp"
#include "recal/pipeline/calibration_store.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/pipeline/reference_model.hpp"
#include "recal/registration/fpfh.hpp"
#include "recal/registration/fpfh_matching.hpp"
#include "recal/registration/ransac.hpp"
#include "recal/registration/registration.hpp"
#include "recal/search/kd_tree.hpp"
#include "recal/sim/scenario.hpp"
#include "support/test_data.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;

constexpr int kThreads = 4;
constexpr int kFrames = 3;

/// Everything a run produced, as raw bits so that NaN (an undefined normal) compares equal to itself.
struct Results {
  std::vector<std::uint32_t> bits;
  std::vector<std::uint32_t> indices;
  std::vector<std::string> labels;  // what each section of `bits` holds, for the failure message

  void add(const char* label, float v) {
    std::uint32_t b;
    std::memcpy(&b, &v, 4);
    bits.push_back(b);
    if (labels.empty() || labels.back() != label) labels.emplace_back(label);
  }
  void add(const char* label, double v) { add(label, static_cast<float>(v)); }
  void add(const char* label, const Eigen::Vector3f& v) {
    for (int k = 0; k < 3; ++k) add(label, v[k]);
  }
  void add_index(std::uint32_t i) { indices.push_back(i); }
  bool operator==(const Results& o) const { return bits == o.bits && indices == o.indices; }
};

/// The scene the recording shows: a box on a floor, seen from above, three frames with the box moving.
Calibration scene_calibration() {
  Calibration c;
  c.camera = testing::small_camera();
  c.T_world_camera = make_pose_rpy(3.0, 0.1, 0.2, Eigen::Vector3d(0.1, -0.2, 1.4));
  return c;
}

struct Shared {
  testing::TempDir dir;
  std::unique_ptr<RecordingReader> recording;
  std::unique_ptr<Backprojector> backprojector;
  PointCloud bunny;  // real scan with estimated normals
  fs::path bunny_file;
  std::unique_ptr<KdTree> tree;
  FpfhFeatures bunny_features;
  std::unique_ptr<FeatureIndex> feature_index;
  std::vector<Eigen::Vector3d> source, target;  // 60% true correspondences under a known motion
  PointCloud moved_bunny;                        // the bunny under a small motion, normals rotated with it
  std::unique_ptr<CalibrationStore> store;
};

std::unique_ptr<Shared> make_shared_inputs(const fs::path& bunny_file) {
  auto s = std::make_unique<Shared>();
  const Calibration calibration = scene_calibration();
  {
    RecordingWriter writer(s->dir / "recording", calibration);
    for (int f = 0; f < kFrames; ++f) {
      Frame frame;
      frame.index = f;
      frame.depth = testing::render_depth(calibration.camera, testing::box_on_floor(1.5, 1.2 - 0.05 * f, 0.3, 0.2),
                                          calibration.depth_scale_m);
      frame.ir = IrImage(calibration.camera.width, calibration.camera.height, static_cast<std::uint16_t>(100 + f));
      writer.write_frame(frame);
    }
  }
  s->recording = std::make_unique<RecordingReader>(s->dir / "recording");
  s->backprojector = std::make_unique<Backprojector>(s->recording->calibration());

  s->bunny_file = bunny_file;
  s->bunny = read_point_cloud(bunny_file);
  NormalOptions normals;
  normals.k = 12;
  estimate_normals(s->bunny, normals);
  s->tree = std::make_unique<KdTree>(s->bunny);
  FpfhOptions fpfh;
  fpfh.radius_m = 0.02f;
  s->bunny_features = compute_fpfh(s->bunny, fpfh);
  s->feature_index = std::make_unique<FeatureIndex>(s->bunny_features.descriptors, s->bunny_features.valid);

  const Eigen::Isometry3d motion = make_pose_rpy(0.2, -0.1, 0.4, Eigen::Vector3d(0.03, 0.01, -0.02));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> box(-0.1, 0.1);
  for (std::size_t i = 0; i < s->bunny.size(); ++i) {
    const Eigen::Vector3d p = s->bunny.points[i].cast<double>();
    s->source.push_back(p);
    s->target.push_back(i % 5 < 3 ? Eigen::Vector3d(motion * p) : Eigen::Vector3d(box(rng), box(rng), box(rng)));
  }
  s->moved_bunny = transformed(s->bunny, make_pose_rpy(0.02, -0.03, 0.05, Eigen::Vector3d(0.004, -0.003, 0.002)));
  s->store = std::make_unique<CalibrationStore>(s->dir / "cell" / "calibration.json");
  s->store->commit(calibration);
  return s;
}

/// One run of everything that may share the inputs; `num_threads` is handed to every call that takes it.
Results run_once(const Shared& s, int num_threads) {
  Results r;
  PointCloud cloud;  // reused across frames, as a per-frame loop does
  for (int index : s.recording->frame_indices()) {
    const Frame frame = s.recording->read_frame(index);
    s.backprojector->backproject(frame.depth, s.recording->calibration().T_world_camera, cloud, &*frame.ir);
    NormalOptions normals;
    normals.num_threads = num_threads;
    estimate_normals(cloud, normals);
    for (std::size_t i = 0; i < cloud.size(); i += 3) {
      r.add("frame points", cloud.points[i]);
      r.add("frame normals", cloud.normals[i]);
      r.add("frame intensities", cloud.intensities[i]);
    }
  }

  PointCloud unorganized = s.bunny;  // the k-d tree path of the normals, on a private copy
  NormalOptions normals;
  normals.k = 10;
  normals.num_threads = num_threads;
  estimate_normals(unorganized, normals);
  for (const Eigen::Vector3f& n : unorganized.normals) r.add("bunny normals", n);
  CovarianceOptions covariances;
  covariances.num_threads = num_threads;
  estimate_covariances(unorganized, covariances);
  for (const Eigen::Matrix3f& c : unorganized.covariances) r.add("bunny covariances", Eigen::Vector3f(c.diagonal()));

  std::vector<Neighbor> neighbors;
  for (std::size_t i = 0; i < s.bunny.size(); i += 2) {
    s.tree->knn(s.bunny.points[i], 8, neighbors);
    for (const Neighbor& n : neighbors) {
      r.add_index(n.index);
      r.add("knn distances", n.distance_sq);
    }
    s.tree->radius(s.bunny.points[i], 0.01f, neighbors);
    r.add_index(static_cast<std::uint32_t>(neighbors.size()));
    Neighbor nearest;
    if (s.tree->nearest(s.bunny.points[i] + Eigen::Vector3f(0.001f, 0, 0), nearest)) r.add_index(nearest.index);
  }

  const PointCloud kept = statistical_outlier_removal(s.bunny, 8, 1.0f, num_threads);
  for (const Eigen::Vector3f& p : kept.points) r.add("outlier removal", p);

  FpfhOptions fpfh;
  fpfh.radius_m = 0.02f;
  fpfh.num_threads = num_threads;
  const FpfhFeatures features = compute_fpfh(s.bunny, fpfh);
  for (Eigen::Index i = 0; i < features.descriptors.size(); ++i) r.add("fpfh", features.descriptors.data()[i]);
  for (std::size_t i = 0; i < features.size(); i += 7) {
    if (!features.valid[i]) continue;
    s.feature_index->knn(features.descriptors.col(static_cast<Eigen::Index>(i)).data(), 3, neighbors);
    for (const Neighbor& n : neighbors) r.add_index(n.index);
  }
  FeatureMatchOptions matching;
  matching.num_threads = num_threads;
  for (const FeatureMatch& m : match_features(s.bunny_features, features, matching)) {
    r.add_index(m.source);
    r.add_index(m.target);
  }

  RansacOptions ransac;
  ransac.seed = 11;
  ransac.inlier_threshold_m = 0.002;
  const RansacResult pose = ransac_pose(s.source, s.target, ransac);
  r.add_index(pose.success ? 1 : 0);
  for (int k = 0; k < 16; ++k) r.add("ransac pose", pose.T_target_source.matrix().data()[k]);
  for (std::uint32_t i : pose.inliers) r.add_index(i);

  for (RegistrationMethod method : {RegistrationMethod::kNicp, RegistrationMethod::kGicp}) {
    RegistrationSettings settings;
    settings.method = method;
    settings.max_correspondence_distance_m = 0.02;
    settings.num_threads = num_threads;
    settings.min_points_per_thread = 1;  // the bunny on as many threads as asked
    const RegistrationResult registered = register_clouds(s.moved_bunny, s.bunny, settings);
    r.add_index(static_cast<std::uint32_t>(registered.status));
    r.add_index(static_cast<std::uint32_t>(registered.iterations));
    for (int k = 0; k < 16; ++k) r.add("registration pose", registered.T_target_source.matrix().data()[k]);
    for (int k = 0; k < 36; ++k) r.add("registration hessian", registered.hessian.data()[k]);
  }

  const Calibration current = s.store->load();
  for (int k = 0; k < 16; ++k) r.add("stored calibration", current.T_world_camera.matrix().data()[k]);
  const PointCloud read_back = read_point_cloud(s.bunny_file);
  for (const Eigen::Vector3f& p : read_back.points) r.add("pcd read", p);
  return r;
}

std::string first_difference(const Results& a, const Results& b) {
  if (a.indices != b.indices) return "indices differ";
  if (a.bits.size() != b.bits.size()) return "different numbers of values";
  for (std::size_t i = 0; i < a.bits.size(); ++i) {
    if (a.bits[i] != b.bits[i]) return "value " + std::to_string(i) + " differs";
  }
  return "";
}

/// Runs `work(t)` on kThreads threads at once; returns each thread's result, or its exception's message in `errors`.
template <typename Work>
auto on_threads(const Work& work, std::vector<std::string>& errors) {
  using Result = decltype(work(0));
  std::vector<Result> results(kThreads);
  errors.assign(kThreads, "");
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      try {
        results[static_cast<std::size_t>(t)] = work(t);
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(t)] = e.what();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  return results;
}

class ConcurrentUse : public ::testing::TestWithParam<int> {};

// Four threads at once, each running everything with `num_threads` OpenMP threads inside, against one serial run.
TEST_P(ConcurrentUse, FourThreadsOverSharedInputsMatchASerialRun) {
  RECAL_SHARED_DATA_OR_SKIP(bunny, "pcl_bunny/bun0.pcd");
  const std::unique_ptr<Shared> shared = make_shared_inputs(bunny);
  const int inner_threads = GetParam();
  const Results serial = run_once(*shared, 1);
  ASSERT_FALSE(serial.bits.empty());
  ASSERT_TRUE(serial.indices.size() > 100);

  std::vector<std::string> errors;
  const std::vector<Results> results = on_threads([&](int) { return run_once(*shared, inner_threads); }, errors);
  for (int t = 0; t < kThreads; ++t) {
    SCOPED_TRACE("thread " + std::to_string(t));
    EXPECT_EQ(errors[static_cast<std::size_t>(t)], "");
    EXPECT_TRUE(results[static_cast<std::size_t>(t)] == serial)
        << first_difference(results[static_cast<std::size_t>(t)], serial);
  }
}

INSTANTIATE_TEST_SUITE_P(InnerThreads, ConcurrentUse, ::testing::Values(1, 2),
                         [](const ::testing::TestParamInfo<int>& row) {
                           return "omp" + std::to_string(row.param);
                         });

// The main job on four threads over one shared ReferenceModel and Recalibrator: a simulated camera bump.
TEST(ConcurrentUse, RecalibrationsOnFourThreadsMatchASerialRun) {
  const sim::ScenarioResult scenario = sim::make_scenario("camera-bump", "x5", 7);
  std::vector<Frame> reference_frames;
  for (const auto& f : scenario.reference.frames) reference_frames.push_back(f.frame);
  const ReferenceModel reference(scenario.reference.calibration, reference_frames, ReferenceOptions{});
  const Recalibrator recalibrator(reference);
  const Frame& current = scenario.current.frames[0].frame;
  auto summary = [&](int) {
    const RecalibrationResult r = recalibrator.recalibrate(current);
    Results out;
    out.add_index(r.accepted ? 1 : 0);
    out.add_index(static_cast<std::uint32_t>(r.reason));
    out.add_index(static_cast<std::uint32_t>(r.fine.iterations));
    for (int k = 0; k < 16; ++k) out.add("new extrinsic", r.T_world_camera.matrix().data()[k]);
    for (int k = 0; k < 36; ++k) out.add("pose covariance", r.fine.covariance.data()[k]);
    return out;
  };
  const Results serial = summary(0);
  EXPECT_EQ(serial.indices[0], 1u) << "the bump should be accepted";
  std::vector<std::string> errors;
  const std::vector<Results> results = on_threads(summary, errors);
  for (int t = 0; t < kThreads; ++t) {
    SCOPED_TRACE("thread " + std::to_string(t));
    EXPECT_EQ(errors[static_cast<std::size_t>(t)], "");
    EXPECT_TRUE(results[static_cast<std::size_t>(t)] == serial)
        << first_difference(results[static_cast<std::size_t>(t)], serial);
  }
}

// Commits from four threads of one process: the store's advisory lock (flock, held per open file description)
// serialises threads as it does processes, so every calibration ends up current or in the history.
TEST(ConcurrentUse, CommitsFromFourThreadsAllLand) {
  testing::TempDir dir;
  const CalibrationStore store(dir / "calibration.json");
  const Calibration base = scene_calibration();
  store.commit(base);
  constexpr int kCommits = 5;
  auto marked = [&](int thread, int commit) {
    Calibration c = base;
    c.T_world_camera.translation().x() = 100.0 * thread + commit;
    return c;
  };
  std::vector<std::string> errors;
  on_threads(
      [&](int t) {
        for (int c = 0; c < kCommits; ++c) store.commit(marked(t, c));
        return 0;
      },
      errors);
  for (const std::string& e : errors) EXPECT_EQ(e, "");

  std::multiset<double> landed = {store.load().T_world_camera.translation().x()};
  for (const fs::path& entry : store.history()) landed.insert(read_calibration(entry).T_world_camera.translation().x());
  std::multiset<double> committed = {base.T_world_camera.translation().x()};
  for (int t = 0; t < kThreads; ++t) {
    for (int c = 0; c < kCommits; ++c) committed.insert(marked(t, c).T_world_camera.translation().x());
  }
  EXPECT_EQ(landed, committed);
}

}  // namespace
}  // namespace recal
