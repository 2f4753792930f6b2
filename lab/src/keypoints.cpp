#include "recal/lab/keypoints.hpp"

#include <cmath>

#include "case_runner.hpp"
#include "sim_common.hpp"
#include "recal/core/pose.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/plot.hpp"
#include "recal/lab/report.hpp"
#include "recal/lab/study_parameters.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/features/keypoint_registration.hpp"
#include "recal/lab/study_keypoint_icp.hpp"
#include "recal/sim/scenario.hpp"

namespace recal::experiments {

std::vector<KeypointCase> keypoint_cases(bool quick) {
  std::vector<KeypointCase> all = {
      {"keypoints-x", "5", "x 5 cm (Table 7)", 0.000792028, 36, 91, true},
      {"keypoints-x", "10", "x 10 cm", 0.000797384, 26, 41, true},
      {"keypoints-x", "15", "x 15 cm", 0.0012012, 21, 86, true},
      {"keypoints-x", "20", "x 20 cm", 0.000635607, 17, 45, true},
      {"keypoints-rotation", "medium", "rotation medium (Table 8)", 2.93e-05, 33, 49, true},
      {"keypoints-rotation", "large", "rotation large", 2.68e-05, 22, 25, true},
      {"keypoints-rotation", "small", "rotation small", 6.72e-05, 18, 130, true},
      {"keypoints-xy", "5", "x 5 cm, y 10 cm (Table 9)", 0.000180908, 17, 36, true},
      {"keypoints-xy", "10", "x 10 cm, y 10 cm", 0.00689097, 15, 17, false},
      {"keypoints-xy", "15", "x 15 cm, y 10 cm", 0.000245106, 16, 15, true},
      {"keypoints-xy", "20", "x 20 cm, y 10 cm", 0.0000302, 18, 6, true},
      {"keypoints-z", "11", "z 11 cm (Table 10)", 0.0000735, 16, 79, true},
  };
  if (!quick) return all;
  return {all[1], all[4]};
}

std::vector<std::string> keypoint_detectors(bool quick) {
  if (quick) return {"orb", "surf", "fast"};
  return detector_names();
}

CorrectnessThresholds keypoint_correctness() { return CorrectnessThresholds{0.01, 1.0}; }

namespace {

const char* const kMethods[] = {"study-icp", "recal"};

struct KeypointRow {
  std::string detector;
  std::string method;
  std::string status;
  double mse_m2 = std::nan("");
  PoseError error;
  bool correct = false;
  double registration_ms = 0;  // CPU time of the registration alone
  double detection_ms = 0;     // CPU time of the current frame's keypoints (detect, describe, lift)
  int reference_keypoints = 0, current_keypoints = 0;
  int matched = 0, inliers = 0;  // recal only
};

struct CaseResult {
  KeypointCase c;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  std::vector<KeypointRow> rows;  // detector-major, kMethods order
  WorldRegistration dense;
};

PointCloud cloud_of(const std::vector<Eigen::Vector3d>& points) {
  PointCloud cloud;
  for (const Eigen::Vector3d& p : points) cloud.push_back(p.cast<float>());
  return cloud;
}

double keypoint_mse(const KeypointFrame& reference, const KeypointFrame& current, const Eigen::Isometry3d& T) {
  if (reference.points.empty()) return std::nan("");
  return nearest_neighbour_mse_m2(cloud_of(current.points), cloud_of(reference.points), T, 0.5);
}

CaseResult run_case(const KeypointCase& c, const std::vector<std::string>& detectors,
                    const std::vector<KeypointRegistration>& registrations, const ExperimentOptions& options,
                    int dense_step) {
  const sim::ScenarioResult scenario = sim::make_scenario(c.scenario, c.variant, options.seed);
  CaseResult result;
  result.c = c;
  result.truth = scenario.T_reference_current;
  const CorrectnessThresholds ok = keypoint_correctness();
  const Frame& reference_frame = scenario.reference.frames.front().frame;
  const Frame& current_frame = scenario.current.frames.front().frame;
  const Calibration& reference_calibration = scenario.reference.calibration;
  const Calibration& current_calibration = scenario.current.calibration;
  for (std::size_t d = 0; d < detectors.size(); ++d) {
    const KeypointRegistration& registration = registrations[d];
    const KeypointFrame reference = registration.prepare(reference_frame, reference_calibration);
    double start = thread_cpu_ms();
    const KeypointFrame current = registration.prepare(current_frame, current_calibration);
    const double detection_ms = thread_cpu_ms() - start;

    KeypointRow study;
    study.detector = detectors[d];
    study.method = kMethods[0];
    start = thread_cpu_ms();
    const StudyKeypointIcpResult icp = study_keypoint_icp(reference, current);
    study.registration_ms = thread_cpu_ms() - start;
    study.status = to_string(icp.registration.status);
    study.mse_m2 = keypoint_mse(reference, current, icp.T_reference_current);
    study.error = pose_error(icp.T_reference_current, scenario.T_reference_current);
    study.correct = icp.converged() && is_correct(study.error, ok);
    study.reference_keypoints = static_cast<int>(icp.reference_points);
    study.current_keypoints = static_cast<int>(icp.current_points);

    KeypointRow own;
    own.detector = detectors[d];
    own.method = kMethods[1];
    start = thread_cpu_ms();
    const KeypointRegistrationResult r = registration.estimate(reference, current);
    own.registration_ms = thread_cpu_ms() - start;
    own.status = to_string(r.status);
    own.reference_keypoints = r.reference_keypoints;
    own.current_keypoints = r.current_keypoints;
    own.matched = r.matched;
    own.inliers = r.inlier_count();
    if (r.ok()) {
      own.mse_m2 = keypoint_mse(reference, current, r.T_reference_current);
      own.error = pose_error(r.T_reference_current, scenario.T_reference_current);
      own.correct = is_correct(own.error, ok);
    } else {
      own.error.translation_m = own.error.rotation_deg = std::nan("");
    }
    study.detection_ms = own.detection_ms = detection_ms;
    result.rows.push_back(study);
    result.rows.push_back(own);
  }
  // Dense ICP on the whole frame in the world frame, the study's comparison (floor kept: it is the study's dense
  // phase-2 setting on a scene the keypoints see as well).
  const PointCloud target = study_world_cloud(reference_frame, reference_calibration, false, dense_step);
  const PointCloud source = study_world_cloud(current_frame, current_calibration, false, dense_step);
  // In the world frame of the stale calibration, judged as the camera's motion.
  const MethodSpec icp{"dense-icp", study_keypoint_settings(RegistrationMethod::kIcp), std::nullopt};
  result.dense = register_in_world(icp, source, target, current_calibration.T_world_camera,
                                   scenario.T_reference_current, ok);
  return result;
}

std::string case_axis_label(std::size_t count) {
  return count == 12 ? "case (1-4 x 5-20 cm, 5-7 rot. medium/large/small, 8-11 x 5-20 + y 10 cm, 12 z 11 cm)"
                     : "case";
}

plot::Figure error_figure(const std::vector<CaseResult>& results, const std::vector<std::string>& detectors,
                          const CorrectnessThresholds& ok) {
  plot::Figure figure;
  figure.title = "Keypoints (study 4.3): true camera pose error per case";
  figure.panel_height_px = 300;
  std::vector<plot::Panel> panels(4);
  const char* titles[] = {"Translation error, study's keypoint ICP", "Translation error, recal (matches + RANSAC)",
                          "Rotation error, study's keypoint ICP", "Rotation error, recal (matches + RANSAC)"};
  for (std::size_t k = 0; k < 4; ++k) {
    panels[k].title = titles[k];
    panels[k].x_label = case_axis_label(results.size());
    panels[k].y_label = k < 2 ? "[m]" : "[deg]";
    panels[k].y_scale = plot::Scale::kLog10;
    panels[k].y_floor = k < 2 ? 1e-5 : 1e-3;
    panels[k].x_min = 0.5;
    panels[k].x_max = static_cast<double>(results.size()) + 0.5;
    panels[k].reference_lines.push_back(k < 2 ? plot::ReferenceLine{ok.translation_m, "1 cm"}
                                              : plot::ReferenceLine{ok.rotation_deg, "1 deg"});
  }
  for (std::size_t d = 0; d < detectors.size(); ++d) {
    for (std::size_t m = 0; m < 2; ++m) {
      plot::Series t, r;
      t.label = r.label = detectors[d];
      t.marker_every = r.marker_every = 1;
      for (std::size_t i = 0; i < results.size(); ++i) {
        const KeypointRow& row = results[i].rows[2 * d + m];
        t.x.push_back(static_cast<double>(i + 1));
        r.x.push_back(static_cast<double>(i + 1));
        t.y.push_back(row.error.translation_m);
        r.y.push_back(row.error.rotation_deg);
      }
      panels[m].series.push_back(t);
      panels[2 + m].series.push_back(r);
    }
  }
  figure.panels = panels;
  return figure;
}

plot::Figure time_figure(const std::vector<CaseResult>& results, const std::vector<std::string>& detectors) {
  plot::Figure figure;
  std::string names;
  for (std::size_t d = 0; d < detectors.size(); ++d) {
    names += (d ? ", " : "") + std::to_string(d + 1) + " " + detectors[d];
  }
  figure.title = "Keypoint vs dense registration time (median over the cases, CPU of one thread)";
  figure.panel_height_px = 380;
  plot::Panel p;
  p.title = "x: " + names;
  p.x_label = "detector";
  p.y_label = "[ms]";
  p.y_scale = plot::Scale::kLog10;
  p.x_min = 0.5;
  p.x_max = static_cast<double>(detectors.size()) + 0.5;
  plot::Series study, own, detection;
  study.label = "study's keypoint ICP";
  own.label = "recal matches + RANSAC";
  detection.label = "keypoints of the current frame";
  for (plot::Series* s : {&study, &own, &detection}) {
    s->line = plot::LineStyle::kNone;
    s->marker_every = 1;
  }
  std::vector<double> dense;
  for (const CaseResult& r : results) dense.push_back(r.dense.cpu_ms);
  for (std::size_t d = 0; d < detectors.size(); ++d) {
    std::vector<double> a, b, c;
    for (const CaseResult& r : results) {
      a.push_back(r.rows[2 * d].registration_ms);
      b.push_back(r.rows[2 * d + 1].registration_ms);
      c.push_back(r.rows[2 * d].detection_ms);
    }
    const double x = static_cast<double>(d + 1);
    study.x.push_back(x);
    study.y.push_back(median(a));
    own.x.push_back(x);
    own.y.push_back(median(b));
    detection.x.push_back(x);
    detection.y.push_back(median(c));
  }
  p.series = {study, own, detection};
  p.reference_lines.push_back({median(dense), "dense ICP (median)"});
  p.reference_lines.push_back({21.25, "study: keypoint ICP mean 21 ms"});
  p.reference_lines.push_back({2236, "study: dense ICP 2236 ms"});
  figure.panels = {p};
  return figure;
}

std::string keypoints_markdown(const std::vector<CaseResult>& results, const std::vector<std::string>& detectors,
                               const ExperimentOptions& options, int dense_step) {
  const CorrectnessThresholds ok = keypoint_correctness();
  std::string md = "# keypoints: the study's Tables 7-10 on the simulated filled bench\n\n";
  md += "The sensor moved in front of the filled bench as in the study's cases; keypoints of the IR image of both "
        "frames lifted to 3D with the depth, then the study's keypoint ICP (from the identity; 0.5 m gate; stop on "
        "1e-8 m^2, 0.1 deg or 100 iterations; floor cut) and recal's KeypointRegistration (descriptor matches, "
        "RANSAC with the depth noise model's threshold, least squares). MSE: eq. (32) over the current frame's "
        "keypoints (reference keypoints within 0.5 m). Correct: within " +
        mm_text(ok.translation_m, 0) + " mm and " + fixed_text(ok.rotation_deg, 0) +
        " deg of the true camera motion (the study judged by eye). Times: CPU time of one thread; registration "
        "only (the current frame's keypoints are the detection column). Seed " +
        std::to_string(options.seed) + (options.quick ? ", quick grid" : "") + ".\n\n";

  md += "## Per detector over all cases\n\n";
  std::vector<std::vector<std::string>> rows;
  for (std::size_t d = 0; d < detectors.size(); ++d) {
    for (std::size_t m = 0; m < 2; ++m) {
      int correct = 0;
      std::vector<double> t, r, ms, kp, det;
      for (const CaseResult& c : results) {
        const KeypointRow& row = c.rows[2 * d + m];
        correct += row.correct;
        t.push_back(row.error.translation_m);
        r.push_back(row.error.rotation_deg);
        ms.push_back(row.registration_ms);
        kp.push_back(row.current_keypoints);
        det.push_back(row.detection_ms);
      }
      rows.push_back({detectors[d], kMethods[m], std::to_string(correct) + "/" + std::to_string(results.size()),
                      mm_text(median(t), 1), mm_text(percentile(t, 100), 1), fixed_text(median(r), 3),
                      fixed_text(median(ms), 2), fixed_text(median(det), 1), fixed_text(median(kp), 0)});
    }
  }
  md += markdown_table({"detector", "method", "correct", "median t error [mm]", "max t error [mm]",
                        "median R error [deg]", "median registration [ms]", "median detection [ms]",
                        "median keypoints"},
                       rows);

  md += "\n## Per case (study's table beside SURF, the study's detector, and recal's best detector per case)\n\n";
  rows.clear();
  std::size_t surf = detectors.size();
  for (std::size_t d = 0; d < detectors.size(); ++d) {
    if (detectors[d] == "surf") surf = d;
  }
  for (const CaseResult& c : results) {
    std::vector<std::string> row = {c.c.title, scientific_text(c.c.study_mse_m2, 3), fixed_text(c.c.study_ms, 0),
                                    std::to_string(c.c.study_keypoints), c.c.study_correct ? "yes" : "no"};
    if (surf < detectors.size()) {
      const KeypointRow& s = c.rows[2 * surf];
      const KeypointRow& o = c.rows[2 * surf + 1];
      row.push_back(scientific_text(s.mse_m2, 3) + ", " + mm_text(s.error.translation_m, 1) + " mm, " +
                    fixed_text(s.error.rotation_deg, 2) + " deg, " + fixed_text(s.registration_ms, 1) + " ms, " +
                    std::to_string(s.current_keypoints) + " kp" + (s.correct ? "" : " **wrong**"));
      row.push_back(o.status == "success" ? mm_text(o.error.translation_m, 1) + " mm, " +
                                                fixed_text(o.error.rotation_deg, 2) + " deg, " +
                                                fixed_text(o.registration_ms, 1) + " ms, " +
                                                std::to_string(o.inliers) + " inliers" + (o.correct ? "" : " **wrong**")
                                          : o.status);
    } else {
      row.push_back("-");
      row.push_back("-");
    }
    std::size_t best = 0;
    for (std::size_t d = 1; d < detectors.size(); ++d) {
      const KeypointRow& a = c.rows[2 * d + 1];
      const KeypointRow& b = c.rows[2 * best + 1];
      const double ea = std::isnan(a.error.translation_m) ? 1e9 : a.error.translation_m;
      const double eb = std::isnan(b.error.translation_m) ? 1e9 : b.error.translation_m;
      if (ea < eb) best = d;
    }
    const KeypointRow& b = c.rows[2 * best + 1];
    row.push_back(detectors[best] + ": " + mm_text(b.error.translation_m, 1) + " mm, " +
                  fixed_text(b.error.rotation_deg, 2) + " deg");
    row.push_back(mm_text(c.dense.error.translation_m, 1) + " mm, " + fixed_text(c.dense.error.rotation_deg, 2) +
                  " deg, " + fixed_text(c.dense.cpu_ms, 0) + " ms");
    rows.push_back(row);
  }
  md += markdown_table({"case", "study MSE", "study ms", "study kp", "study correct", "SURF + study ICP (ours)",
                        "SURF + recal", "best detector, recal", "dense ICP"},
                       rows);

  std::vector<double> dense, study_surf, recal_all;
  for (const CaseResult& c : results) {
    dense.push_back(c.dense.cpu_ms);
    for (std::size_t d = 0; d < detectors.size(); ++d) {
      if (d == surf) study_surf.push_back(c.rows[2 * d].registration_ms);
      recal_all.push_back(c.rows[2 * d + 1].registration_ms);
    }
  }
  int dense_correct = 0;
  for (const CaseResult& c : results) dense_correct += c.dense.correct;
  md += "\n## Keypoint vs dense registration time\n\n";
  md += markdown_table(
      {"", "study", "recal (this run)"},
      {{"dense ICP from the identity", "2236 ms (clean table)",
        fixed_text(median(dense), 0) + " ms median (" + std::to_string(results.front().dense.source_points) +
            " points, every " + std::to_string(dense_step) + ". pixel; correct " + std::to_string(dense_correct) +
            "/" + std::to_string(results.size()) + ")"},
       {"keypoint ICP (SURF)", "21.25 ms mean",
        study_surf.empty() ? "-" : fixed_text(median(study_surf), 2) + " ms median"},
       {"recal matches + RANSAC (all detectors)", "-", fixed_text(median(recal_all), 2) + " ms median"}});
  md += "\n![errors](keypoints_error.png)\n\n![time](keypoints_time.png)\n";
  return md;
}

}  // namespace

ExperimentOutput run_keypoints(const ExperimentOptions& options, const std::filesystem::path& directory) {
  const std::vector<KeypointCase> cases = keypoint_cases(options.quick);
  const std::vector<std::string> detectors = keypoint_detectors(options.quick);
  std::vector<KeypointRegistration> registrations;
  for (const std::string& d : detectors) {
    KeypointRegistrationOptions o;
    o.features = parse_feature_config(d);
    registrations.emplace_back(o);
  }
  const int dense_step = options.quick ? 8 : 2;
  ProgressTracker progress(options.progress, "keypoints", cases.size());
  progress.start_stage("every detector, keypoint ICP, recal, dense ICP per case");
  std::vector<CaseResult> results(cases.size());
  run_cases(cases.size(), options.num_threads, progress, [&](std::size_t i) {
    results[i] = run_case(cases[i], detectors, registrations, options, dense_step);
  });

  ExperimentOutput output;
  output.directory = directory;
  CsvTable csv;
  csv.header = {"scenario",       "variant",           "title",           "detector",        "method",
                "status",         "mse_m2",            "translation_error_m", "rotation_error_deg", "correct",
                "registration_ms", "detection_ms",     "reference_keypoints", "current_keypoints", "matched",
                "inliers",        "study_mse_m2",      "study_ms",        "study_keypoints", "study_correct"};
  CsvTable dense;
  dense.header = {"scenario", "variant", "status", "iterations", "mse_m2", "translation_error_m",
                  "rotation_error_deg", "correct", "cpu_ms", "points"};
  for (const CaseResult& r : results) {
    for (const KeypointRow& row : r.rows) {
      csv.add_row({r.c.scenario, r.c.variant, r.c.title, row.detector, row.method, row.status,
                   csv_number(row.mse_m2), csv_number(row.error.translation_m), csv_number(row.error.rotation_deg),
                   row.correct ? "1" : "0", csv_number(row.registration_ms), csv_number(row.detection_ms),
                   std::to_string(row.reference_keypoints), std::to_string(row.current_keypoints),
                   std::to_string(row.matched), std::to_string(row.inliers), csv_number(r.c.study_mse_m2),
                   csv_number(r.c.study_ms), std::to_string(r.c.study_keypoints), r.c.study_correct ? "1" : "0"});
      ++output.cases;
    }
    dense.add_row({r.c.scenario, r.c.variant, r.dense.status, std::to_string(r.dense.iterations),
                   csv_number(r.dense.mse_m2), csv_number(r.dense.error.translation_m),
                   csv_number(r.dense.error.rotation_deg), r.dense.correct ? "1" : "0", csv_number(r.dense.cpu_ms),
                   std::to_string(r.dense.source_points)});
    ++output.cases;
  }
  const std::vector<std::pair<std::string, const CsvTable*>> tables = {{"keypoints.csv", &csv},
                                                                        {"keypoints_dense.csv", &dense}};
  for (const auto& [name, table] : tables) {
    write_csv(*table, directory / name);
    output.files.push_back(directory / name);
  }
  plot::write_figure_png(error_figure(results, detectors, keypoint_correctness()), directory / "keypoints_error.png");
  output.files.push_back(directory / "keypoints_error.png");
  plot::write_figure_png(time_figure(results, detectors), directory / "keypoints_time.png");
  output.files.push_back(directory / "keypoints_time.png");
  write_text_file(directory / "summary.md", keypoints_markdown(results, detectors, options, dense_step));
  output.summary = directory / "summary.md";
  output.files.push_back(output.summary);
  return output;
}

}  // namespace recal::experiments
