#include "recal/lab/suite.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>

#include "case_runner.hpp"
#include "sim_common.hpp"
#include "recal/core/pose.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/plot.hpp"
#include "recal/lab/report.hpp"
#include "recal/features/feature_config.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/random.hpp"

namespace recal::experiments {

std::vector<SuiteScenario> suite_scenarios(std::uint64_t seed, bool quick) {
  const std::size_t count = quick ? 10 : 500;
  std::vector<SuiteScenario> out;
  for (std::size_t i = 0; i < count; ++i) {
    sim::RandomStream random(sim::hash_keys(seed, 0x5017e, i));
    SuiteScenario s;
    s.index = i;
    // 60 % camera bumps, 20 % bench shifts, 20 % large motions, interleaved so that any prefix is a mix.
    const std::size_t slot = i % 10;
    s.kind = slot < 6 ? "camera-bump" : slot < 8 ? "bench-shift" : "large";
    const double u_scene = random.uniform();
    s.scene = u_scene < 0.6 ? "filled-bench" : u_scene < 0.9 ? "cluttered-bench" : "empty-table";
    s.scene_seed = s.scene == "empty-table" || random.uniform() < 0.5 ? 0 : 1 + random.below(1000);
    s.spec = sim::scenario_spec("static", "none", sim::hash_keys(seed, 0x5eed, i));
    s.spec.name = "suite-" + s.kind;
    s.spec.scene = s.scene;
    const std::uint64_t motion_seed = sim::hash_keys(seed, 0x307, i);
    if (s.kind == "camera-bump") {
      s.spec.camera_motion = sim::random_motion(random.uniform(0.0, 0.20), deg_to_rad(random.uniform(0.0, 10.0)),
                                                motion_seed);
    } else if (s.kind == "large") {
      s.spec.camera_motion = sim::random_motion(random.uniform(0.20, 0.50), deg_to_rad(random.uniform(10.0, 45.0)),
                                                motion_seed);
    } else {
      // Pushed along the floor: horizontal translation, rotation about the vertical.
      const double distance = random.uniform(0.0, 0.20);
      const double heading = random.uniform(0.0, 2 * M_PI);
      s.spec.bench_motion.translation_m = distance * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
      s.spec.bench_motion.rotation_rad = Eigen::Vector3d(0, 0, deg_to_rad(random.uniform(-10.0, 10.0)));
    }
    const double u_people = random.uniform();
    s.spec.people_current = u_people >= 0.4;
    s.spec.people_reference = u_people >= 0.7;
    const double noise[] = {1.0, 1.5, 2.0, 3.0};
    s.spec.noise_scale_current = noise[random.below(4)];
    s.noise_in_calibration = s.spec.noise_scale_current > 1 && random.uniform() < 0.5;
    s.spec.description = s.kind + " on " + s.scene;
    out.push_back(s);
  }
  return out;
}

namespace {

struct SuiteRow {
  SuiteScenario scenario;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  RecalibrationResult result;
  double translation_error_m = 0, rotation_error_deg = 0;
  double simulate_ms = 0, reference_ms = 0, recalibrate_cpu_ms = 0;
  double repeat_total_ms = 0;  ///< the same frame recalibrated again at once (caches warm)
  bool within() const {
    return translation_error_m <= kSuiteMaxTranslationErrorM && rotation_error_deg <= kSuiteMaxRotationErrorDeg;
  }
  bool success() const { return result.accepted && within(); }
  bool accepted_wrong() const { return result.accepted && !within(); }
};

double wall_ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// The Recalibrator's defaults, but for a first detector asked for (--detector).
ReferenceOptions reference_options_of(const ExperimentOptions& options) {
  ReferenceOptions reference;
  if (!options.detector.empty()) reference.keypoints.features = parse_feature_config(options.detector);
  return reference;
}

// "fast+brief, then orb": the coarse stage's detectors in the order they are tried.
std::string detectors_text(const ExperimentOptions& options) {
  std::string text;
  for (const FeatureConfig& f : coarse_detectors(reference_options_of(options))) {
    const std::string descriptor = f.effective_descriptor();
    text += (text.empty() ? "" : ", then ") + (descriptor == f.detector ? f.detector : f.detector + "+" + descriptor);
  }
  return text;
}

SuiteRow run_one(const SuiteScenario& s, const ReferenceOptions& reference_options) {
  SuiteRow row;
  row.scenario = s;
  auto start = std::chrono::steady_clock::now();
  const sim::ScenarioResult scenario = sim::run_scenario(sim::builtin_scene(s.scene, s.scene_seed), s.spec);
  row.simulate_ms = wall_ms_since(start);
  row.truth = scenario.T_reference_current;
  start = std::chrono::steady_clock::now();
  Calibration calibration = scenario.reference.calibration;
  if (s.noise_in_calibration) {
    DepthNoiseModel& n = calibration.depth_noise;
    const double k = s.spec.noise_scale_current;
    n = DepthNoiseModel{k * n.a_mm, k * n.b_mm_per_m, k * n.c_mm_per_m2};
  }
  const auto model =
      std::make_shared<const ReferenceModel>(calibration, frames_of(scenario.reference), reference_options);
  row.reference_ms = wall_ms_since(start);
  const Recalibrator recalibrator(model, RecalibrationOptions{});
  const double cpu_start = thread_cpu_ms();
  row.result = recalibrator.recalibrate(scenario.current.frames.front().frame);
  row.recalibrate_cpu_ms = thread_cpu_ms() - cpu_start;
  // The first call on a new reference model finds its data in no cache; a monitor that has watched the cell for a
  // while, or the next frame, is between the two.
  row.repeat_total_ms = recalibrator.recalibrate(scenario.current.frames.front().frame).timings.total_ms;
  row.translation_error_m = translation_distance_m(row.result.T_reference_current, row.truth);
  row.rotation_error_deg = rad_to_deg(rotation_distance_rad(row.result.T_reference_current, row.truth));
  return row;
}

std::string vector_text(const Eigen::Vector3d& v, double scale, int digits) {
  return fixed_text(scale * v.x(), digits) + ", " + fixed_text(scale * v.y(), digits) + ", " +
         fixed_text(scale * v.z(), digits);
}

const sim::Motion& moved(const SuiteScenario& s) {
  return s.kind == "bench-shift" ? s.spec.bench_motion : s.spec.camera_motion;
}

std::string motion_text(const SuiteScenario& s) {
  const sim::Motion& m = moved(s);
  return (s.kind == "bench-shift" ? "bench " : "camera ") + std::string("t = (") +
         vector_text(m.translation_m, 100, 1) + ") cm, r = (" + vector_text(m.rotation_rad, 180 / M_PI, 2) +
         ") deg";
}

plot::Figure error_figure(const std::vector<SuiteRow>& rows) {
  plot::Figure figure;
  figure.title = "Suite: error of the result against the true camera motion";
  figure.panel_height_px = 340;
  plot::Panel t, r;
  t.title = "Translation error";
  t.x_label = "true camera translation [m]";
  t.y_label = "[m]";
  t.y_floor = 1e-5;
  t.reference_lines.push_back({kSuiteMaxTranslationErrorM, "5 mm"});
  r.title = "Rotation error";
  r.x_label = "true camera rotation [deg]";
  r.y_label = "[deg]";
  r.y_floor = 1e-3;
  r.reference_lines.push_back({kSuiteMaxRotationErrorDeg, "0.25 deg"});
  for (plot::Panel* p : {&t, &r}) p->y_scale = plot::Scale::kLog10;
  const char* labels[] = {"accepted, right", "ACCEPTED, WRONG", "rejected"};
  const plot::Color colors[] = {{30, 140, 60}, {220, 20, 20}, {150, 150, 150}};
  const plot::Marker markers[] = {plot::Marker::kCircle, plot::Marker::kCross, plot::Marker::kPlus};
  for (int k = 0; k < 3; ++k) {
    plot::Series st, sr;
    st.label = sr.label = labels[k];
    st.color = sr.color = colors[k];
    st.marker = sr.marker = markers[k];
    st.line = sr.line = plot::LineStyle::kNone;
    st.marker_every = sr.marker_every = 1;
    for (const SuiteRow& row : rows) {
      const int cls = row.success() ? 0 : row.result.accepted ? 1 : 2;
      if (cls != k) continue;
      st.x.push_back(row.truth.translation().norm());
      st.y.push_back(row.translation_error_m);
      sr.x.push_back(rad_to_deg(rotation_angle_rad(row.truth)));
      sr.y.push_back(row.rotation_error_deg);
    }
    t.series.push_back(st);
    r.series.push_back(sr);
  }
  figure.panels = {t, r};
  return figure;
}

std::vector<std::pair<std::string, std::vector<double>>> stage_times(const std::vector<SuiteRow>& rows) {
  std::vector<std::pair<std::string, std::vector<double>>> stages = {
      {"prepare", {}}, {"mode", {}}, {"coarse", {}}, {"fine", {}}, {"verdict", {}}, {"total", {}}};
  for (const SuiteRow& row : rows) {
    const RecalibrationTimings& t = row.result.timings;
    const double v[] = {t.prepare_ms, t.mode_ms, t.coarse_ms, t.fine_ms, t.verdict_ms, t.total_ms};
    for (std::size_t k = 0; k < stages.size(); ++k) stages[k].second.push_back(v[k]);
  }
  return stages;
}

plot::Figure time_figure(const std::vector<SuiteRow>& rows) {
  plot::Figure figure;
  figure.title = "Suite: recalibration time per stage (wall), scenarios sorted by each stage's time";
  plot::Panel p;
  p.title = "time per stage";
  p.x_label = "fraction of scenarios";
  p.y_label = "[ms]";
  p.y_scale = plot::Scale::kLog10;
  p.y_floor = 0.01;
  for (auto& [name, values] : stage_times(rows)) {
    std::sort(values.begin(), values.end());
    plot::Series s;
    s.label = name;
    for (std::size_t i = 0; i < values.size(); ++i) {
      s.x.push_back(values.size() > 1 ? static_cast<double>(i) / static_cast<double>(values.size() - 1) : 0.0);
      s.y.push_back(values[i]);
    }
    p.series.push_back(s);
  }
  figure.panels = {p};
  return figure;
}

std::string percent_text(std::size_t part, std::size_t whole) {
  return whole ? fixed_text(100.0 * static_cast<double>(part) / static_cast<double>(whole), 1) + " %" : "-";
}

std::string suite_markdown(const std::vector<SuiteRow>& rows, const ExperimentOptions& options, double wall_s) {
  std::string md = "# suite: recalibration on seeded simulated scenarios\n\n";
  md += std::to_string(rows.size()) + " scenarios (seed " + std::to_string(options.seed) +
        (options.quick ? ", quick" : "") + "), each: simulate the reference and the current recording (one frame " +
        "each), build the reference model, recalibrate the current frame (Recalibrator defaults: auto mode, IR "
        "keypoints: " + detectors_text(options) + ", NICP, one thread). Noise xK: the current recording's depth "
        "noise K times the simulated Kinect "
        "v2's; \"in the calibration\": the calibration's depth_noise model scaled by K too, \"calibration x1\": "
        "left at the default. Success: accepted and within " + mm_text(kSuiteMaxTranslationErrorM, 0) +
        " mm and " + fixed_text(kSuiteMaxRotationErrorDeg, 2) + " deg of the truth. " +
        std::to_string(options.num_threads) +
        " scenario(s) at a time; the whole run took " + fixed_text(wall_s, 0) + " s wall.\n\n";

  std::map<std::string, std::vector<const SuiteRow*>> by_kind;
  for (const SuiteRow& row : rows) {
    by_kind["all"].push_back(&row);
    by_kind[row.scenario.kind].push_back(&row);
    by_kind["scene " + row.scenario.scene].push_back(&row);
    by_kind[std::string(row.scenario.spec.people_current ? "people in current" : "no people in current")]
        .push_back(&row);
    const double noise = row.scenario.spec.noise_scale_current;
    by_kind["noise x" + fixed_text(noise, 1) +
            (noise == 1 ? "" : row.scenario.noise_in_calibration ? ", in the calibration" : ", calibration x1")]
        .push_back(&row);
  }
  std::vector<std::vector<std::string>> table;
  std::vector<std::string> order = {"all", "camera-bump", "bench-shift", "large"};
  for (const auto& [k, v] : by_kind) {
    if (std::find(order.begin(), order.end(), k) == order.end()) order.push_back(k);
  }
  for (const std::string& k : order) {
    const auto it = by_kind.find(k);
    if (it == by_kind.end()) continue;
    std::size_t success = 0, wrong = 0, rejected = 0, rejected_right = 0;
    for (const SuiteRow* r : it->second) {
      success += r->success();
      wrong += r->accepted_wrong();
      rejected += !r->result.accepted;
      rejected_right += !r->result.accepted && r->within();
    }
    table.push_back({k, std::to_string(it->second.size()), percent_text(success, it->second.size()),
                     wrong ? "**" + std::to_string(wrong) + "**" : "0", std::to_string(rejected),
                     std::to_string(rejected_right)});
  }
  md += "## Outcome\n\n";
  md += markdown_table({"scenarios", "count", "success", "accepted and wrong", "rejected",
                        "rejected although within the tolerance"},
                       table);

  md += "\n## Accepted and wrong\n\n";
  std::size_t wrong_count = 0;
  table.clear();
  for (const SuiteRow& row : rows) {
    if (!row.accepted_wrong()) continue;
    ++wrong_count;
    table.push_back({std::to_string(row.scenario.index), std::to_string(row.scenario.spec.seed),
                     row.scenario.scene +
                         (row.scenario.scene_seed ? " (layout " + std::to_string(row.scenario.scene_seed) + ")" : ""),
                     motion_text(row.scenario), mm_text(row.translation_error_m, 2),
                     fixed_text(row.rotation_error_deg, 3), to_string(row.result.mode),
                     to_string(row.result.coarse_source), row.result.explanation});
  }
  if (wrong_count == 0) {
    md += "None: every accepted result was within the tolerance.\n";
  } else {
    md += "**" + std::to_string(wrong_count) + " accepted result(s) outside the tolerance** (index and seed "
          "reproduce them with `suite_scenarios`):\n\n";
    md += markdown_table({"index", "spec seed", "scene", "motion", "t error [mm]", "R error [deg]", "mode", "coarse",
                          "explanation"},
                         table);
  }

  md += "\n## Rejections by reason\n\n";
  std::map<std::string, std::size_t> reasons;
  for (const SuiteRow& row : rows) {
    if (!row.result.accepted) ++reasons[to_string(row.result.reason)];
  }
  table.clear();
  for (const auto& [reason, n] : reasons) table.push_back({reason, std::to_string(n)});
  md += table.empty() ? "No rejection.\n" : markdown_table({"reason", "count"}, table);

  md += "\n## Error of the accepted results\n\n";
  std::vector<double> t, r;
  for (const SuiteRow& row : rows) {
    if (!row.result.accepted) continue;
    t.push_back(row.translation_error_m);
    r.push_back(row.rotation_error_deg);
  }
  md += markdown_table({"", "median", "p95", "max"},
                       {{"translation [mm]", mm_text(percentile(t, 50), 3), mm_text(percentile(t, 95), 3),
                         mm_text(percentile(t, 100), 3)},
                        {"rotation [deg]", fixed_text(percentile(r, 50), 4), fixed_text(percentile(r, 95), 4),
                         fixed_text(percentile(r, 100), 4)}});

  md += "\n## Time per stage (wall, one thread per scenario)\n\n";
  table.clear();
  for (const auto& [name, values] : stage_times(rows)) {
    table.push_back({name, fixed_text(percentile(values, 50), 2), fixed_text(percentile(values, 95), 2),
                     fixed_text(percentile(values, 100), 2)});
  }
  std::vector<double> cpu, repeat, simulate, reference;
  for (const SuiteRow& row : rows) {
    cpu.push_back(row.recalibrate_cpu_ms);
    repeat.push_back(row.repeat_total_ms);
    simulate.push_back(row.simulate_ms);
    reference.push_back(row.reference_ms);
  }
  table.push_back({"total, CPU of the thread", fixed_text(percentile(cpu, 50), 2), fixed_text(percentile(cpu, 95), 2),
                   fixed_text(percentile(cpu, 100), 2)});
  table.push_back({"total, the same frame again at once", fixed_text(percentile(repeat, 50), 2),
                   fixed_text(percentile(repeat, 95), 2), fixed_text(percentile(repeat, 100), 2)});
  table.push_back({"(simulation of both recordings)", fixed_text(percentile(simulate, 50), 1),
                   fixed_text(percentile(simulate, 95), 1), fixed_text(percentile(simulate, 100), 1)});
  table.push_back({"(reference model, once per cell)", fixed_text(percentile(reference, 50), 1),
                   fixed_text(percentile(reference, 95), 1), fixed_text(percentile(reference, 100), 1)});
  md += markdown_table({"stage", "median [ms]", "p95 [ms]", "max [ms]"}, table);
  md += "\n![errors](suite_errors.png)\n\n![time](suite_time.png)\n";
  return md;
}

}  // namespace

ExperimentOutput run_suite(const ExperimentOptions& options, const std::filesystem::path& directory) {
  const ReferenceOptions reference_options = reference_options_of(options);
  const std::vector<SuiteScenario> scenarios = suite_scenarios(options.seed, options.quick);
  ProgressTracker progress(options.progress, "suite", scenarios.size());
  progress.start_stage("simulate, reference model, recalibrate");
  std::vector<SuiteRow> rows(scenarios.size());
  const auto start = std::chrono::steady_clock::now();
  run_cases(scenarios.size(), options.num_threads, progress,
            [&](std::size_t i) { rows[i] = run_one(scenarios[i], reference_options); });
  const double wall_s = wall_ms_since(start) / 1e3;

  ExperimentOutput output;
  output.directory = directory;
  output.cases = rows.size();
  CsvTable csv;
  csv.header = {"index", "kind", "scene", "scene_seed", "spec_seed", "people_reference", "people_current",
                "noise_scale", "noise_in_calibration", "tx_m", "ty_m", "tz_m", "rx_deg", "ry_deg", "rz_deg",
                "true_translation_m",
                "true_rotation_deg", "accepted", "reason", "mode", "coarse_source", "keypoint_inliers",
                "keypoint_detector",
                "translation_error_m", "rotation_error_deg", "success", "accepted_wrong", "prepare_ms", "mode_ms",
                "coarse_ms", "fine_ms", "verdict_ms", "total_ms", "total_cpu_ms", "repeat_total_ms", "simulate_ms",
                "reference_ms", "explanation"};
  for (const SuiteRow& row : rows) {
    const sim::Motion& m = moved(row.scenario);
    const RecalibrationTimings& t = row.result.timings;
    csv.add_row({std::to_string(row.scenario.index), row.scenario.kind, row.scenario.scene,
                 std::to_string(row.scenario.scene_seed), std::to_string(row.scenario.spec.seed),
                 row.scenario.spec.people_reference ? "1" : "0", row.scenario.spec.people_current ? "1" : "0",
                 csv_number(row.scenario.spec.noise_scale_current), row.scenario.noise_in_calibration ? "1" : "0",
                 csv_number(m.translation_m.x()),
                 csv_number(m.translation_m.y()), csv_number(m.translation_m.z()),
                 csv_number(rad_to_deg(m.rotation_rad.x())), csv_number(rad_to_deg(m.rotation_rad.y())),
                 csv_number(rad_to_deg(m.rotation_rad.z())), csv_number(row.truth.translation().norm()),
                 csv_number(rad_to_deg(rotation_angle_rad(row.truth))), row.result.accepted ? "1" : "0",
                 to_string(row.result.reason), to_string(row.result.mode), to_string(row.result.coarse_source),
                 std::to_string(row.result.keypoint_inliers), row.result.keypoint_detector,
                 csv_number(row.translation_error_m),
                 csv_number(row.rotation_error_deg), row.success() ? "1" : "0", row.accepted_wrong() ? "1" : "0",
                 csv_number(t.prepare_ms), csv_number(t.mode_ms), csv_number(t.coarse_ms), csv_number(t.fine_ms),
                 csv_number(t.verdict_ms), csv_number(t.total_ms), csv_number(row.recalibrate_cpu_ms),
                 csv_number(row.repeat_total_ms),
                 csv_number(row.simulate_ms), csv_number(row.reference_ms), row.result.explanation});
  }
  write_csv(csv, directory / "suite.csv");
  output.files.push_back(directory / "suite.csv");
  plot::write_figure_png(error_figure(rows), directory / "suite_errors.png");
  output.files.push_back(directory / "suite_errors.png");
  plot::write_figure_png(time_figure(rows), directory / "suite_time.png");
  output.files.push_back(directory / "suite_time.png");
  write_text_file(directory / "summary.md", suite_markdown(rows, options, wall_s));
  output.summary = directory / "summary.md";
  output.files.push_back(output.summary);
  return output;
}

}  // namespace recal::experiments
