#include "recal/lab/select_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "case_runner.hpp"
#include "sim_common.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/plot.hpp"
#include "recal/lab/report.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/recording.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/random.hpp"
#include "recal/sim/scenario.hpp"

namespace recal::experiments {

Frame reproject_frame(const Frame& frame, const Calibration& calibration, const Eigen::Isometry3d& T_reference_current,
                      double noise_scale, std::uint64_t seed) {
  const int w = calibration.camera.width, h = calibration.camera.height;
  if (frame.depth.width != w || frame.depth.height != h) {
    throw Error("reproject_frame: the frame's size differs from the calibration's", ErrorKind::kBadInput);
  }
  const PointCloud cloud = backproject(frame, calibration, Eigen::Isometry3d::Identity());
  const Eigen::Isometry3d T_current_reference = T_reference_current.inverse();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> z_buffer(static_cast<std::size_t>(w) * h, inf);
  std::vector<int> source(static_cast<std::size_t>(w) * h, -1);  // reference pixel seen at each current pixel
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    const Eigen::Vector3d p = T_current_reference * cloud.points[i].cast<double>();
    if (p.z() <= 0) continue;
    const Eigen::Vector2d px = calibration.camera.project(p);
    if (!calibration.camera.contains(px.x(), px.y())) continue;
    const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
    const std::size_t k = static_cast<std::size_t>(v) * w + u;
    if (p.z() < z_buffer[k]) {
      z_buffer[k] = static_cast<float>(p.z());
      source[k] = static_cast<int>(i);
    }
  }
  // Forward projection leaves one-pixel cracks where the surface is stretched: fill a hole whose 8 neighbours are
  // mostly set from the nearest of them (the foreground, so that edges do not bleed the background forward).
  std::vector<float> filled_z = z_buffer;
  std::vector<int> filled_source = source;
  for (int v = 1; v + 1 < h; ++v) {
    for (int u = 1; u + 1 < w; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * w + u;
      if (source[k] >= 0) continue;
      int set = 0;
      std::size_t best = k;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const std::size_t n = static_cast<std::size_t>(v + dv) * w + (u + du);
          if (source[n] < 0) continue;
          ++set;
          if (best == k || z_buffer[n] < z_buffer[best]) best = n;
        }
      }
      if (set >= 5) {
        filled_z[k] = z_buffer[best];
        filled_source[k] = source[best];
      }
    }
  }
  Frame out;
  out.index = frame.index;
  out.timestamp_s = frame.timestamp_s;
  out.depth = DepthImage(w, h, 0);
  if (frame.ir) out.ir = IrImage(w, h, 0);
  const std::uint16_t max_raw = std::numeric_limits<std::uint16_t>::max() - 1;
  for (std::size_t k = 0; k < filled_source.size(); ++k) {
    if (filled_source[k] < 0) continue;
    double z = filled_z[k];
    if (noise_scale > 0) {
      sim::RandomStream random(sim::hash_keys(seed, 0xde97, k));
      z += noise_scale * calibration.depth_noise.sigma_m(z) * random.gaussian();
    }
    const double raw = std::round(z / calibration.depth_scale_m);
    if (raw < 1 || raw > max_raw) continue;
    out.depth.pixels[k] = static_cast<std::uint16_t>(raw);
    if (frame.ir) out.ir->pixels[k] = frame.ir->pixels[static_cast<std::size_t>(filled_source[k])];
  }
  return out;
}

std::vector<DetectorScore> rank_detectors(std::vector<DetectorScore> scores, double time_budget_ms) {
  auto key = [](double v) { return std::isnan(v) ? std::numeric_limits<double>::infinity() : v; };
  std::stable_sort(scores.begin(), scores.end(), [&](const DetectorScore& a, const DetectorScore& b) {
    if (a.successes != b.successes) return a.successes > b.successes;
    const bool a_affordable = a.median_time_ms <= time_budget_ms, b_affordable = b.median_time_ms <= time_budget_ms;
    if (a_affordable != b_affordable) return a_affordable;
    if (key(a.median_translation_error_m) != key(b.median_translation_error_m)) {
      return key(a.median_translation_error_m) < key(b.median_translation_error_m);
    }
    return a.median_time_ms < b.median_time_ms;
  });
  return scores;
}

namespace {

constexpr double kSuccessTranslationM = 0.01;
constexpr double kSuccessRotationDeg = 1.0;

struct Perturbation {
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  // T_reference_current
  double noise_scale = 1;
  Frame current;
};

struct Trial {
  std::string status;
  double translation_error_m = std::nan("");
  double rotation_error_deg = std::nan("");
  double time_ms = 0;
  int inliers = 0;
  bool success = false;
};

struct Cell {
  std::string name;  // recording path or built-in cell
  Calibration calibration;
  Frame reference;
  std::vector<Perturbation> perturbations;
};

Cell make_cell(const ExperimentOptions& options, int count) {
  Cell cell;
  std::vector<sim::Motion> motions;
  std::vector<double> noise;
  for (int i = 0; i < count; ++i) {
    sim::RandomStream random(sim::hash_keys(options.seed, 0x5e1ec7, static_cast<std::uint64_t>(i)));
    const double distance = random.uniform(0.02, 0.15), angle = deg_to_rad(random.uniform(1.0, 8.0));
    motions.push_back(sim::random_motion(distance, angle, sim::hash_keys(options.seed, 0x307, i)));
    noise.push_back(i % 2 ? 2.0 : 1.0);
  }
  if (options.reference.empty()) {
    cell.name = "simulated filled-bench";
    const sim::Scene scene = sim::builtin_scene("filled-bench");
    for (int i = 0; i < count; ++i) {
      sim::ScenarioSpec spec = sim::scenario_spec("static", "none", options.seed);
      spec.name = "select-detector";
      spec.camera_motion = motions[i];
      spec.noise_scale_current = noise[i];
      const sim::ScenarioResult s = sim::run_scenario(scene, spec);
      if (i == 0) {
        cell.calibration = s.reference.calibration;
        cell.reference = s.reference.frames.front().frame;
      }
      cell.perturbations.push_back({s.T_reference_current, noise[i], s.current.frames.front().frame});
    }
    return cell;
  }
  const RecordingReader recording(options.reference);
  if (recording.frame_count() == 0) throw Error(options.reference.string(), "the recording has no frame");
  cell.name = options.reference.string();
  cell.calibration = recording.calibration();
  cell.reference = recording.read_frame(recording.frame_indices().front());
  for (int i = 0; i < count; ++i) {
    // The camera motion about the camera centre, as the simulator's camera bump: R' = exp(r) R, t' = t + d in the
    // camera frame here (there is no room frame in a recording).
    const Eigen::Isometry3d truth = motions[i].apply(Eigen::Isometry3d::Identity());
    cell.perturbations.push_back({truth, noise[i],
                                  reproject_frame(cell.reference, cell.calibration, truth, noise[i],
                                                  sim::hash_keys(options.seed, 0xf2a, i))});
  }
  return cell;
}

std::string markdown(const Cell& cell, const std::vector<DetectorScore>& ranking, const ExperimentOptions& options) {
  std::string md = "# select-detector: the keypoint detector for this work cell\n\n";
  md += "Cell: " + cell.name + ". " + std::to_string(cell.perturbations.size()) +
        " perturbations of its reference frame (camera moved 2-15 cm and 1-8 deg in seeded random directions, depth "
        "noise x1 or x2; " +
        (options.reference.empty() ? std::string("rendered by the simulator") :
                                     std::string("the reference frame reprojected into the moved camera")) +
        "), each registered onto the reference with KeypointRegistration (matches + RANSAC) per detector. Success: "
        "within " + mm_text(kSuccessTranslationM, 0) + " mm and " + fixed_text(kSuccessRotationDeg, 0) +
        " deg of the truth. Ranking: successes, then a median time within " + fixed_text(kDetectorTimeBudgetMs, 0) +
        " ms (one thread), then the median translation error, then the time. Seed " + std::to_string(options.seed) +
        (options.quick ? ", quick" : "") + ".\n\n";
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 0; i < ranking.size(); ++i) {
    const DetectorScore& s = ranking[i];
    rows.push_back({std::to_string(i + 1), s.detector, std::to_string(s.successes) + "/" + std::to_string(s.trials),
                    mm_text(s.median_translation_error_m, 2), fixed_text(s.median_rotation_error_deg, 3),
                    fixed_text(s.median_time_ms, 1), fixed_text(s.median_inliers, 0)});
  }
  md += markdown_table({"rank", "detector", "successes", "median t error [mm]", "median R error [deg]",
                        "median time [ms]", "median inliers"},
                       rows);
  md += "\nChosen: **" + ranking.front().detector + "**, written as keypoint_detector into calibration.json next to "
        "this summary (copy it over the recording's calibration.json; `recal recalibrate` and the reference model "
        "then use it unless --detector says otherwise).\n\n![errors](select_detector.png)\n";
  return md;
}

}  // namespace

ExperimentOutput run_select_detector(const ExperimentOptions& options, const std::filesystem::path& directory) {
  const int count = options.quick ? 3 : 10;
  const std::vector<std::string> detectors =
      options.quick ? std::vector<std::string>{"orb", "surf", "fast"} : detector_names();
  ProgressTracker progress(options.progress, "select-detector", detectors.size());
  progress.start_stage("perturbing the reference");
  const Cell cell = make_cell(options, count);
  progress.start_stage("registering the perturbations per detector");
  std::vector<std::vector<Trial>> trials(detectors.size(), std::vector<Trial>(cell.perturbations.size()));
  run_cases(detectors.size(), options.num_threads, progress, [&](std::size_t d) {
    KeypointRegistrationOptions o;
    o.features = parse_feature_config(detectors[d]);
    const KeypointRegistration registration(o);
    const KeypointFrame reference = registration.prepare(cell.reference, cell.calibration);
    for (std::size_t i = 0; i < cell.perturbations.size(); ++i) {
      const Perturbation& p = cell.perturbations[i];
      Trial& t = trials[d][i];
      const double start = thread_cpu_ms();
      const KeypointRegistrationResult r = registration.estimate(reference, p.current, cell.calibration);
      t.time_ms = thread_cpu_ms() - start;
      t.status = to_string(r.status);
      t.inliers = r.inlier_count();
      if (!r.ok()) continue;
      t.translation_error_m = translation_distance_m(r.T_reference_current, p.truth);
      t.rotation_error_deg = rad_to_deg(rotation_distance_rad(r.T_reference_current, p.truth));
      t.success = t.translation_error_m <= kSuccessTranslationM && t.rotation_error_deg <= kSuccessRotationDeg;
    }
  });

  ExperimentOutput output;
  output.directory = directory;
  CsvTable csv;
  csv.header = {"perturbation", "true_translation_m", "true_rotation_deg", "noise_scale", "detector", "status",
                "translation_error_m", "rotation_error_deg", "success", "inliers", "time_ms"};
  std::vector<DetectorScore> scores;
  for (std::size_t d = 0; d < detectors.size(); ++d) {
    DetectorScore s;
    s.detector = detectors[d];
    std::vector<double> t, r, ms, inl;
    for (std::size_t i = 0; i < cell.perturbations.size(); ++i) {
      const Trial& tr = trials[d][i];
      const Perturbation& p = cell.perturbations[i];
      csv.add_row({std::to_string(i), csv_number(p.truth.translation().norm()),
                   csv_number(rad_to_deg(rotation_angle_rad(p.truth))), csv_number(p.noise_scale), detectors[d],
                   tr.status, csv_number(tr.translation_error_m), csv_number(tr.rotation_error_deg),
                   tr.success ? "1" : "0", std::to_string(tr.inliers), csv_number(tr.time_ms)});
      ++output.cases;
      ++s.trials;
      s.successes += tr.success;
      t.push_back(tr.translation_error_m);
      r.push_back(tr.rotation_error_deg);
      ms.push_back(tr.time_ms);
      inl.push_back(tr.inliers);
    }
    // percentile() skips NaN: trials without a pose do not count towards the medians of the errors.
    s.median_translation_error_m = percentile(t, 50);
    s.median_rotation_error_deg = percentile(r, 50);
    s.median_time_ms = percentile(ms, 50);
    s.median_inliers = percentile(inl, 50);
    scores.push_back(s);
  }
  const std::vector<DetectorScore> ranking = rank_detectors(scores);
  write_csv(csv, directory / "select_detector.csv");
  output.files.push_back(directory / "select_detector.csv");
  CsvTable ranked;
  ranked.header = {"rank", "detector", "trials", "successes", "median_translation_error_m",
                   "median_rotation_error_deg", "median_time_ms", "median_inliers"};
  for (std::size_t i = 0; i < ranking.size(); ++i) {
    const DetectorScore& s = ranking[i];
    ranked.add_row({std::to_string(i + 1), s.detector, std::to_string(s.trials), std::to_string(s.successes),
                    csv_number(s.median_translation_error_m), csv_number(s.median_rotation_error_deg),
                    csv_number(s.median_time_ms), csv_number(s.median_inliers)});
  }
  write_csv(ranked, directory / "select_detector_ranking.csv");
  output.files.push_back(directory / "select_detector_ranking.csv");

  plot::Figure figure;
  figure.title = "select-detector: KeypointRegistration error per perturbation";
  figure.panel_height_px = 340;
  plot::Panel pt;
  pt.title = "translation error (missing: no pose)";
  pt.x_label = "perturbation";
  pt.y_label = "[m]";
  pt.y_scale = plot::Scale::kLog10;
  pt.y_floor = 1e-5;
  pt.reference_lines.push_back({kSuccessTranslationM, "success below 1 cm"});
  for (std::size_t d = 0; d < detectors.size(); ++d) {
    plot::Series s;
    s.label = detectors[d];
    s.marker_every = 1;
    for (std::size_t i = 0; i < cell.perturbations.size(); ++i) {
      s.x.push_back(static_cast<double>(i));
      s.y.push_back(trials[d][i].translation_error_m);
    }
    pt.series.push_back(s);
  }
  figure.panels = {pt};
  plot::write_figure_png(figure, directory / "select_detector.png");
  output.files.push_back(directory / "select_detector.png");

  Calibration chosen = cell.calibration;
  chosen.keypoint_detector = ranking.front().detector;
  write_calibration(directory / "calibration.json", chosen);
  output.files.push_back(directory / "calibration.json");
  write_text_file(directory / "summary.md", markdown(cell, ranking, options));
  output.summary = directory / "summary.md";
  output.files.push_back(output.summary);
  return output;
}

}  // namespace recal::experiments
