// Keypoint benchmarks on a real 512 x 424 time-of-flight IR frame (the Azure Kinect recording of the shared data,
// its central 512 x 424 with the matching depth), single thread (cv::setNumThreads(1); recal's SURF and BRIEF with
// num_threads 1, and 2 where stated):
//   BM_Extract/<spec>       tone map + detect + describe, every detector of the study
//   BM_OrbAndLifting        ORB with 1000 features + lifting to 3D (target <= 5 ms)
//   BM_SurfVersusSift       recal's SURF (64-D, detect + describe) and OpenCV's SIFT on the same 8-bit image
//   BM_Match/<matcher>      descriptor matching of two frames (ratio test + mutual check)
//   BM_Flow                 Lucas-Kanade tracks of the lifted keypoints, forward-backward checked
//   BM_KeypointRegistration the coarse stage for one current frame against a prepared reference
// Run:   build/bench/bench_features [--benchmark_repetitions=5]
// Tables for docs/FEATURES.md (quality, not speed):
//        build/bench/bench_features --table        detectors: count, time, repeatability, matching precision
//        build/bench/bench_features --tone-table   tone maps per detector on the real IR frame
//        build/bench/bench_features --registration-table   keypoint registration against ground truth (RGB-D data)
// Needs the shared data (RECAL_SHARED_DATA, default ../shared/data); without it the program says so and exits.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>
#include <unistd.h>
#include <ctime>
#include <functional>

#include "recal/core/pose.hpp"
#include "recal/features/cv_view.hpp"
#include "recal/features/evaluation.hpp"
#include "recal/features/feature_extractor.hpp"
#include "recal/features/flow.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/features/lifting.hpp"
#include "recal/features/matching.hpp"
#include "recal/lab/study_keypoint_icp.hpp"
#include "recal/features/surf.hpp"
#include "recal/features/tone_map.hpp"
#include "recal/io/importers.hpp"
#include "recal/io/recording.hpp"
#include "recal/sim/scenario.hpp"

namespace recal {
namespace {

namespace fs = std::filesystem;

fs::path shared_data(const std::string& relative) {
  const char* env = std::getenv("RECAL_SHARED_DATA");
  const fs::path root = env && *env ? fs::path(env) : fs::path(RECAL_SHARED_DATA_DEFAULT);
  const fs::path p = root / relative;
  return fs::exists(p) ? p : fs::path();
}

// The real frame: 512 x 424 from the centre of the Azure Kinect's 640 x 576 NFOV frame, intrinsics shifted to match.
struct IrFrame {
  Calibration calibration;
  Frame frame;
  bool ok = false;
};

Frame crop(const Frame& full, const cv::Rect& r) {
  Frame out;
  out.index = full.index;
  out.depth = to_image16(cv_view(full.depth)(r).clone());
  out.ir = to_image16(cv_view(*full.ir)(r).clone());
  return out;
}

const IrFrame& ir_frame() {
  static const IrFrame frame = [] {
    IrFrame f;
    const fs::path mkv = shared_data("azure_kinect_pyk4a_recording/recording.mkv");
    if (mkv.empty()) return f;
    const fs::path dir = fs::temp_directory_path() / ("recal_bench_features_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    import_dataset(mkv, dir / "azure");
    const RecordingReader reader(dir / "azure");
    const Frame full = reader.read_frame(reader.frame_indices().front());
    const cv::Rect r((full.depth.width - 512) / 2, (full.depth.height - 424) / 2, 512, 424);
    f.frame = crop(full, r);
    f.calibration = reader.calibration();
    f.calibration.camera.width = 512;
    f.calibration.camera.height = 424;
    f.calibration.camera.cx -= r.x;
    f.calibration.camera.cy -= r.y;
    fs::remove_all(dir);
    f.ok = true;
    return f;
  }();
  return frame;
}

// The same frame seen after a small camera motion, approximated in the image: 2 degrees and 1 % scale about the
// centre, depth warped alike (nearest, so no mixed depths) - enough to exercise matching and flow at their cost.
const Frame& moved_frame() {
  static const Frame moved = [] {
    const Frame& f = ir_frame().frame;
    const cv::Matx33d H = rotation_scale_homography({256, 212}, 2.0, 1.01);
    Frame out;
    out.index = 1;
    cv::Mat ir, depth;
    cv::warpPerspective(cv_view(*f.ir), ir, cv::Mat(H), cv::Size(512, 424), cv::INTER_LINEAR);
    cv::warpPerspective(cv_view(f.depth), depth, cv::Mat(H), cv::Size(512, 424), cv::INTER_NEAREST);
    out.ir = to_image16(ir);
    out.depth = to_image16(depth);
    return out;
  }();
  return moved;
}

bool require_frame(benchmark::State& state) {
  if (ir_frame().ok) return true;
  state.SkipWithError("shared data missing: set RECAL_SHARED_DATA");
  return false;
}

void BM_Extract(benchmark::State& state, const std::string& spec) {
  if (!require_frame(state)) return;
  const auto extractor = make_feature_extractor(spec);
  const cv::Mat ir = cv_view(*ir_frame().frame.ir);
  std::size_t count = 0;
  for (auto _ : state) {
    const Features f = extractor->extract_ir(ir);
    count = f.size();
    benchmark::DoNotOptimize(f.descriptors.data);
  }
  state.SetLabel(std::to_string(count) + " keypoints");
}

void BM_OrbAndLifting(benchmark::State& state) {
  if (!require_frame(state)) return;
  const bool with_tone_map = state.range(0) != 0;
  const auto extractor = make_feature_extractor("orb:max=1000");
  const KeypointLifter lifter(ir_frame().calibration);
  const cv::Mat ir = cv_view(*ir_frame().frame.ir);
  const cv::Mat gray8 = tone_map(ir, extractor->config().effective_tone_map());
  std::size_t lifted = 0, count = 0;
  for (auto _ : state) {
    const Features f = with_tone_map ? extractor->extract_ir(ir) : extractor->extract(gray8);
    const LiftedKeypoints points = lifter.lift(ir_frame().frame.depth, f.keypoints);
    count = f.size();
    lifted = points.size();
    benchmark::DoNotOptimize(points.points.data());
  }
  state.SetLabel(std::string(with_tone_map ? "tone map + ORB + lifting" : "ORB + lifting (8-bit input)") + ", " +
                 std::to_string(count) + " keypoints, " + std::to_string(lifted) + " lifted");
}
BENCHMARK(BM_OrbAndLifting)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Side by side on one 8-bit image: recal's SURF (64-D, detection + description) and OpenCV's SIFT. Variant 2 is
// SURF with as many keypoints as SIFT finds (threshold 0, the strongest kept), since description costs per keypoint.
void BM_SurfVersusSift(benchmark::State& state) {
  if (!require_frame(state)) return;
  const bool surf = state.range(0) != 1;
  const int threads = static_cast<int>(state.range(1));
  const cv::Mat gray8 = tone_map(cv_view(*ir_frame().frame.ir), default_tone_map("surf"));
  SurfOptions options;
  options.num_threads = threads;
  if (state.range(0) == 2) {
    std::vector<cv::KeyPoint> sift;
    cv::SIFT::create()->detect(gray8, sift);
    options.hessian_threshold = 0;
    options.max_features = static_cast<int>(sift.size());
  }
  const Surf own(options);
  std::size_t count = 0;
  cv::setNumThreads(threads);
  for (auto _ : state) {
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    if (surf) {
      own.detect_and_describe(gray8, cv::Mat(), keypoints, descriptors);
    } else {
      cv::SIFT::create()->detectAndCompute(gray8, cv::noArray(), keypoints, descriptors);
    }
    count = keypoints.size();
    benchmark::DoNotOptimize(descriptors.data);
  }
  cv::setNumThreads(1);
  state.SetLabel(std::string(surf ? (state.range(0) == 2 ? "recal SURF 64-D at SIFT's count" : "recal SURF 64-D")
                                   : "OpenCV SIFT") +
                 ", " + std::to_string(threads) +
                 " thread(s), " + std::to_string(count) + " keypoints");
}
BENCHMARK(BM_SurfVersusSift)
    ->Args({0, 1})
    ->Args({2, 1})
    ->Args({1, 1})
    ->Args({0, 2})
    ->Args({2, 2})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond);

void BM_Match(benchmark::State& state, const std::string& spec, MatcherType matcher) {
  if (!require_frame(state)) return;
  const auto extractor = make_feature_extractor(spec);
  const Features a = extractor->extract_ir(cv_view(*ir_frame().frame.ir));
  const Features b = extractor->extract_ir(cv_view(*moved_frame().ir));
  MatchOptions options;
  options.matcher = matcher;
  std::size_t count = 0;
  for (auto _ : state) {
    const std::vector<cv::DMatch> matches = match_features(b, a, options);
    count = matches.size();
    benchmark::DoNotOptimize(matches.data());
  }
  state.SetLabel(std::to_string(a.size()) + " x " + std::to_string(b.size()) + " descriptors, " +
                 std::to_string(count) + " matches");
}

void BM_Flow(benchmark::State& state) {
  if (!require_frame(state)) return;
  const auto extractor = make_feature_extractor("orb:max=500");
  const ToneMapOptions tone = extractor->config().effective_tone_map();
  const cv::Mat a = tone_map(cv_view(*ir_frame().frame.ir), tone);
  const cv::Mat b = tone_map(cv_view(*moved_frame().ir), tone);
  const std::vector<cv::Point2f> points = extractor->extract(a).points();
  int tracked = 0;
  for (auto _ : state) {
    const FlowTracks tracks = track_points(a, b, points);
    tracked = tracks.tracked;
    benchmark::DoNotOptimize(tracks.points.data());
  }
  state.SetLabel(std::to_string(points.size()) + " points, " + std::to_string(tracked) + " tracked");
}
BENCHMARK(BM_Flow)->Unit(benchmark::kMillisecond);

void BM_KeypointRegistration(benchmark::State& state, const std::string& spec, CorrespondenceSource source) {
  if (!require_frame(state)) return;
  KeypointRegistrationOptions options;
  options.features = parse_feature_config(spec);
  options.source = source;
  const KeypointRegistration registration(options);
  const KeypointFrame reference = registration.prepare(ir_frame().frame, ir_frame().calibration);
  KeypointRegistrationResult result;
  for (auto _ : state) {
    result = registration.estimate(reference, moved_frame(), ir_frame().calibration);
    benchmark::DoNotOptimize(result.T_reference_current.data());
  }
  state.SetLabel(to_string(result.status) + ", " + std::to_string(result.matched) + " matched, " +
                 std::to_string(result.inlier_count()) + " inliers");
}

const std::vector<std::string>& extractor_specs() {
  static const std::vector<std::string> specs = {"harris", "harris+orb", "fast+brief", "fast+brief512", "fast+orb",
                                                 "sift",   "surf",       "surf128",    "usurf",         "orb",
                                                 "brisk",  "akaze",      "kaze"};
  return specs;
}

void register_benchmarks() {
  for (const std::string& spec : extractor_specs()) {
    benchmark::RegisterBenchmark(("BM_Extract/" + spec).c_str(), BM_Extract, spec)->Unit(benchmark::kMillisecond);
  }
  for (const std::string spec : {"orb", "surf"}) {
    benchmark::RegisterBenchmark(("BM_Match/bf/" + spec).c_str(), BM_Match, spec, MatcherType::kBruteForce)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_Match/flann/" + spec).c_str(), BM_Match, spec, MatcherType::kFlann)
        ->Unit(benchmark::kMillisecond);
  }
  for (const std::string spec : {"orb", "surf", "fast+brief"}) {
    benchmark::RegisterBenchmark(("BM_KeypointRegistration/matches/" + spec).c_str(), BM_KeypointRegistration, spec,
                                 CorrespondenceSource::kDescriptorMatches)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("BM_KeypointRegistration/flow/orb", BM_KeypointRegistration, std::string("orb"),
                               CorrespondenceSource::kFlowTracks)
      ->Unit(benchmark::kMillisecond);
}

// ---- tables for docs/FEATURES.md ----

cv::Mat crop_gray(const fs::path& file) {
  if (file.empty()) return {};
  const cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  if (image.empty()) return image;
  return image(cv::Rect((image.cols - 512) / 2, (image.rows - 424) / 2, 512, 424)).clone();
}

// CPU time of the calling thread [ms]: with OpenCV and recal on one thread it is the single-thread cost, whatever
// else the machine runs.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

double median_cpu_ms(const std::function<void()>& body, int runs) {
  std::vector<double> times;
  for (int i = 0; i < runs; ++i) {
    const double start = thread_cpu_ms();
    body();
    times.push_back(thread_cpu_ms() - start);
  }
  std::nth_element(times.begin(), times.begin() + runs / 2, times.end());
  return times[static_cast<std::size_t>(runs / 2)];
}

int print_detector_table() {
  if (!ir_frame().ok) {
    std::fprintf(stderr, "shared data missing: set RECAL_SHARED_DATA\n");
    return 1;
  }
  // Images: the real IR frame (tone-mapped per detector below) and three real grey frames (TUM, 7-Scenes, Redwood).
  std::vector<cv::Mat> grey;
  for (const char* relative : {"tum_fr1_xyz_dvo_pairs/case_1/img_prev.png",
                               "7scenes_tsdf_fusion_sample/rgbd-frames/frame-000150.color.png",
                               "open3d_redwood_livingroom1_sample/color/00000.jpg"}) {
    cv::Mat image = crop_gray(shared_data(relative));
    if (!image.empty()) grey.push_back(image);
  }
  const std::vector<ImageDistortion> rotation = {{5, 1, 0}, {10, 1, 0}, {20, 1, 0}, {90, 1, 0}};
  const std::vector<ImageDistortion> scale = {{0, 0.9, 0}, {0, 1.1, 0}, {0, 1.25, 0}};
  const std::vector<ImageDistortion> noise = {{0, 1, 4}, {0, 1, 8}};
  const std::vector<ImageDistortion> homography_like = {{4, 0.95, 2}, {-6, 1.05, 2}};
  std::printf("| detector | keypoints | lifted | CPU time [ms] | rep. rotation | rep. scale | rep. noise | precision | "
              "correct |\n|---|---|---|---|---|---|---|---|---|\n");
  const cv::Mat ir = cv_view(*ir_frame().frame.ir);
  for (const std::string& spec : extractor_specs()) {
    const auto extractor = make_feature_extractor(spec);
    const Features f = extractor->extract_ir(ir);
    const KeypointLifter lifter(ir_frame().calibration);
    const std::size_t lifted = lifter.lift(ir_frame().frame.depth, f.keypoints).size();
    const double ms = median_cpu_ms([&] { extractor->extract_ir(ir); }, 11);
    std::vector<cv::Mat> images = grey;
    images.push_back(tone_map(ir, extractor->config().effective_tone_map()));
    const DistortionScore r = evaluate_under_distortion(*extractor, images, rotation);
    const DistortionScore s = evaluate_under_distortion(*extractor, images, scale);
    const DistortionScore n = evaluate_under_distortion(*extractor, images, noise);
    const DistortionScore h = evaluate_under_distortion(*extractor, images, homography_like);
    std::printf("| %s | %zu | %zu | %.1f | %.2f | %.2f | %.2f | %.3f | %.0f |\n", spec.c_str(), f.size(), lifted, ms,
                r.repeatability, s.repeatability, n.repeatability, h.precision, h.correct);
    std::fflush(stdout);
  }
  // The bar for recal's SURF: repeatability at least ORB's with as many keypoints (ORB keeps its strongest
  // that many), per family of distortions.
  std::printf("\n| family | SURF repeatability | ORB at SURF's count | SURF keypoints |\n|---|---|---|---|\n");
  const auto surf = make_feature_extractor("surf:max=0");
  std::vector<cv::Mat> images = grey;
  images.push_back(tone_map(ir, surf->config().effective_tone_map()));
  for (const auto& [name, family] : std::vector<std::pair<std::string, std::vector<ImageDistortion>>>{
           {"rotation 5, 10, 20, 90 deg", rotation}, {"scale 0.9, 1.1, 1.25", scale}, {"noise 4, 8 grey levels", noise}}) {
    const DistortionScore mine = evaluate_under_distortion(*surf, images, family);
    const auto orb = make_feature_extractor("orb:max=" + std::to_string(static_cast<int>(mine.keypoints)));
    const DistortionScore theirs = evaluate_under_distortion(*orb, images, family);
    std::printf("| %s | %.2f | %.2f | %.0f |\n", name.c_str(), mine.repeatability, theirs.repeatability, mine.keypoints);
  }
  return 0;
}

// The study's phase-3 cases (section 4.3) as simulator scenarios.
const std::vector<std::pair<std::string, std::string>>& study_cases() {
  static const std::vector<std::pair<std::string, std::string>> cases = {
      {"keypoints-x", "5"},  {"keypoints-x", "10"},  {"keypoints-x", "15"},  {"keypoints-x", "20"},
      {"keypoints-rotation", "medium"}, {"keypoints-rotation", "large"}, {"keypoints-rotation", "small"},
      {"keypoints-xy", "5"}, {"keypoints-xy", "10"}, {"keypoints-xy", "15"}, {"keypoints-xy", "20"},
      {"keypoints-z", "11"}};
  return cases;
}

KeypointRegistration registration_for(const std::string& spec, CorrespondenceSource source) {
  KeypointRegistrationOptions options;
  options.features = parse_feature_config(spec);
  options.source = source;
  return KeypointRegistration(options);
}

int print_tone_table() {
  if (!ir_frame().ok) {
    std::fprintf(stderr, "shared data missing: set RECAL_SHARED_DATA\n");
    return 1;
  }
  // The full 640 x 576 frame would include the unmeasured corners of the NFOV hexagon; the 512 x 424 crop has none
  // to speak of, so every grid cell counts.
  const cv::Mat ir = cv_view(*ir_frame().frame.ir);
  const cv::Matx33d H = rotation_scale_homography({256, 212}, 4, 1.02);
  cv::Mat moved;
  cv::warpPerspective(ir, moved, cv::Mat(H), ir.size(), cv::INTER_LINEAR);
  const cv::Mat mask_a = overlap_mask(ir.size(), H.inv(), ir.size(), 8) & (ir > 0);
  const cv::Mat mask_b = overlap_mask(ir.size(), H, ir.size(), 8) & (moved > 0);
  const std::vector<std::pair<std::string, std::string>> tones = {
      {"fixed raw / 256", ""},        {"log", "tone=log,clahe=0"},
      {"gamma 2.2", "tone=gamma,clahe=0"}, {"log + CLAHE 2", "tone=log,clahe=1,clahe_clip=2"},
      {"log + CLAHE 4", "tone=log,clahe=1,clahe_clip=4"}, {"gamma + CLAHE 2", "tone=gamma,clahe=1,clahe_clip=2"}};
  std::printf("| detector | tone map | keypoints | coverage | repeatability | correct matches |\n|---|---|---|---|---|---|\n");
  for (const std::string detector : {"harris", "fast", "sift", "surf", "orb", "brisk", "akaze", "kaze"}) {
    for (const auto& [name, keys] : tones) {
      const auto extractor = make_feature_extractor(detector + ":max=500" + (keys.empty() ? "" : "," + keys));
      Features a, b;
      if (keys.empty()) {
        cv::Mat fa, fb;
        ir.convertTo(fa, CV_8U, 1.0 / 256);
        moved.convertTo(fb, CV_8U, 1.0 / 256);
        a = extractor->extract(fa, mask_a);
        b = extractor->extract(fb, mask_b);
      } else {
        a = extractor->extract_ir(ir, mask_a);
        b = extractor->extract_ir(moved, mask_b);
      }
      std::set<int> cells;
      for (const cv::KeyPoint& k : a.keypoints) cells.insert(static_cast<int>(k.pt.y / 53) * 10 + static_cast<int>(k.pt.x / 64));
      const Repeatability rep = repeatability(a.keypoints, b.keypoints, H, ir.size(), ir.size(), 2.0);
      const MatchingPrecision p = matching_precision(a.keypoints, b.keypoints, match_features(a, b), H);
      const bool is_default = !keys.empty() && extractor->config().effective_tone_map().curve == default_tone_map(detector).curve &&
                              extractor->config().effective_tone_map().clahe == default_tone_map(detector).clahe &&
                              extractor->config().effective_tone_map().clahe_clip_limit == default_tone_map(detector).clahe_clip_limit;
      std::printf("| %s | %s%s | %zu | %.2f | %.2f | %d |\n", detector.c_str(), name.c_str(), is_default ? " (default)" : "",
                  a.size(), cells.size() / 64.0, rep.rate(), p.correct);
    }
  }
  // CLAHE clip 2 against 4 on the simulator's Kinect v2 IR: RANSAC inliers of descriptor matches summed over the
  // study's twelve cases.
  std::vector<sim::ScenarioResult> scenarios;
  for (const auto& [name, variant] : study_cases()) scenarios.push_back(sim::make_scenario(name, variant, 1));
  std::printf("\n| detector | inliers, clip 2 | inliers, clip 4 |\n|---|---|---|\n");
  for (const std::string detector : {"harris", "fast", "sift", "surf", "orb", "brisk", "akaze", "kaze"}) {
    int inliers[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      const KeypointRegistration registration =
          registration_for(detector + (k == 0 ? ":clahe_clip=2" : ":clahe_clip=4"), CorrespondenceSource::kDescriptorMatches);
      for (const sim::ScenarioResult& scenario : scenarios) {
        const KeypointRegistrationResult r = registration.estimate(
            registration.prepare(scenario.reference.frames[0].frame, scenario.reference.calibration),
            scenario.current.frames[0].frame, scenario.current.calibration);
        inliers[k] += r.inlier_count();
      }
    }
    std::printf("| %s | %d | %d |\n", detector.c_str(), inliers[0], inliers[1]);
    std::fflush(stdout);
  }
  return 0;
}

// Keypoint registration against ground truth on the real RGB-D data in the shared folder (colour registered to
// depth stands in for IR): every detector, descriptor matches and flow tracks.
int print_registration_table() {
  struct Pair {
    const char* name;
    const char* dataset;
    int reference, current;
  };
  const std::vector<Pair> pairs = {{"TUM fr1_xyz case 1", "tum_fr1_xyz_dvo_pairs/case_1", 0, 1},
                                   {"TUM fr1_xyz case 2", "tum_fr1_xyz_dvo_pairs/case_2", 0, 1},
                                   {"Redwood living room 0-1", "open3d_redwood_livingroom1_sample", 0, 1},
                                   {"Redwood living room 0-4", "open3d_redwood_livingroom1_sample", 0, 4}};
  const fs::path scratch = fs::temp_directory_path() / ("recal_bench_registration_" + std::to_string(::getpid()));
  std::printf("| data | motion | detector | source | status | error [deg] | error [mm] | matched | inliers | "
              "CPU time [ms] |\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Pair& pair : pairs) {
    const fs::path input = shared_data(pair.dataset);
    if (input.empty()) continue;
    const fs::path recording = scratch / pair.dataset;
    if (!fs::exists(recording)) import_dataset(input, recording);
    const RecordingReader reader(recording);
    const std::optional<GroundTruth> truth = reader.ground_truth();
    const Eigen::Isometry3d T_truth =
        truth->find(pair.reference)->T_world_camera.inverse() * truth->find(pair.current)->T_world_camera;
    const Frame reference = reader.read_frame(pair.reference), current = reader.read_frame(pair.current);
    for (const std::string spec : {"harris", "fast+brief", "sift", "surf", "orb", "brisk", "akaze", "kaze"}) {
      for (const CorrespondenceSource source :
           {CorrespondenceSource::kDescriptorMatches, CorrespondenceSource::kFlowTracks}) {
        const KeypointRegistration registration = registration_for(spec, source);
        const KeypointFrame prepared = registration.prepare(reference, reader.calibration());
        KeypointRegistrationResult result;
        const double ms = median_cpu_ms([&] { result = registration.estimate(prepared, current, reader.calibration()); }, 3);
        std::printf("| %s | %.1f deg, %.0f mm | %s | %s | %s | %.2f | %.1f | %d | %d | %.1f |\n", pair.name,
                    rad_to_deg(rotation_angle_rad(T_truth)), T_truth.translation().norm() * 1e3, spec.c_str(),
                    to_string(source).c_str(), to_string(result.status).c_str(),
                    rad_to_deg(rotation_distance_rad(result.T_reference_current, T_truth)),
                    translation_distance_m(result.T_reference_current, T_truth) * 1e3, result.matched,
                    result.inlier_count(), ms);
        std::fflush(stdout);
      }
    }
  }
  fs::remove_all(scratch);

  // The study's phase-3 cases in the simulator (filled bench, sensor moved): each case's error for three detectors.
  std::printf("\n| study case | truth | ORB matches | ORB flow | SURF matches | SURF flow | FAST+BRIEF matches | "
              "FAST+BRIEF flow |\n|---|---|---|---|---|---|---|---|\n");
  const std::vector<std::pair<std::string, std::string>>& cases = study_cases();
  for (const auto& [name, variant] : cases) {
    const sim::ScenarioResult scenario = sim::make_scenario(name, variant, 1);
    const Eigen::Isometry3d& T = scenario.T_reference_current;
    std::printf("| %s %s | %.1f deg, %.0f mm |", name.c_str(), variant.c_str(), rad_to_deg(rotation_angle_rad(T)),
                T.translation().norm() * 1e3);
    for (const std::string spec : {"orb", "surf", "fast+brief"}) {
      for (const CorrespondenceSource source :
           {CorrespondenceSource::kDescriptorMatches, CorrespondenceSource::kFlowTracks}) {
        const KeypointRegistration registration = registration_for(spec, source);
        const KeypointRegistrationResult result =
            registration.estimate(registration.prepare(scenario.reference.frames[0].frame, scenario.reference.calibration),
                                  scenario.current.frames[0].frame, scenario.current.calibration);
        if (result.ok()) {
          std::printf(" %.2f deg, %.1f mm |", rad_to_deg(rotation_distance_rad(result.T_reference_current, T)),
                      translation_distance_m(result.T_reference_current, T) * 1e3);
        } else {
          std::printf(" %s |", to_string(result.status).c_str());
        }
      }
    }
    std::printf("\n");
    std::fflush(stdout);
  }

  // The study's method on the same cases: ICP and NICP on the SURF keypoint clouds (study_keypoint_icp), against
  // recal's method on the same keypoints (descriptor matches + RANSAC).
  std::printf("\n| study case | ICP (study) | NICP (study) | ICP MSE [m^2] | recal, SURF matches |\n|---|---|---|---|---|\n");
  for (const auto& [name, variant] : cases) {
    const sim::ScenarioResult scenario = sim::make_scenario(name, variant, 1);
    const Eigen::Isometry3d& T = scenario.T_reference_current;
    const KeypointRegistration registration = registration_for("surf", CorrespondenceSource::kDescriptorMatches);
    const KeypointFrame reference = registration.prepare(scenario.reference.frames[0].frame, scenario.reference.calibration);
    const KeypointFrame current = registration.prepare(scenario.current.frames[0].frame, scenario.current.calibration);
    auto error = [&](bool ok, const Eigen::Isometry3d& estimate, const std::string& status) {
      if (!ok) return status;
      char text[64];
      std::snprintf(text, sizeof text, "%.2f deg, %.1f mm", rad_to_deg(rotation_distance_rad(estimate, T)),
                    translation_distance_m(estimate, T) * 1e3);
      return std::string(text);
    };
    StudyKeypointIcpOptions nicp;
    nicp.method = RegistrationMethod::kNicp;
    const StudyKeypointIcpResult a = study_keypoint_icp(reference, current);
    const StudyKeypointIcpResult b = study_keypoint_icp(reference, current, nicp);
    const KeypointRegistrationResult c = registration.estimate(reference, current);
    std::printf("| %s %s | %s | %s | %.1e | %s |\n", name.c_str(), variant.c_str(),
                error(a.converged(), a.T_reference_current, to_string(a.registration.status)).c_str(),
                error(b.converged(), b.T_reference_current, to_string(b.registration.status)).c_str(),
                a.registration.mse_m2, error(c.ok(), c.T_reference_current, to_string(c.status)).c_str());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace
}  // namespace recal

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--table") return recal::print_detector_table();
    if (std::string(argv[i]) == "--tone-table") return recal::print_tone_table();
    if (std::string(argv[i]) == "--registration-table") return recal::print_registration_table();
  }
  recal::register_benchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
