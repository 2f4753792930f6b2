#include "recal/lab/workcell.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "case_runner.hpp"
#include "sim_common.hpp"
#include "recal/core/pose.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/plot.hpp"
#include "recal/lab/report.hpp"
#include "recal/lab/study_parameters.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/scenario.hpp"

namespace recal::experiments {

std::vector<WorkcellCase> workcell_cases(bool quick) {
  std::vector<WorkcellCase> all = {
      {"full", "empty-table", "full cloud (Table 3)", true, 0.0113928, 0.0122722, 0.0125727, 72996, 9262, 9062},
      {"no-people", "empty-table", "without people (Table 4)", true, 0.000890277, 0.00160265, 0.000932435, 2971, 7404,
       1676},
      {"no-floor", "empty-table", "without people and floor (Table 5)", true, 0.00101227, 0.00212299, 0.00126207,
       2038, 3241, 758},
      {"no-noise", "empty-table", "without noise around the table (Table 6)", true, 3.60e-05, 3.521e-04, 3.40e-05,
       2236, 685, 409},
      {"bench-shift", "filled-bench", "filled bench pushed (not in the study)", false, 0, 0, 0, 0, 0, 0},
  };
  if (!quick) return all;
  return {all[0], all[2], all[4]};
}

std::vector<MethodSpec> workcell_methods() {
  std::vector<MethodSpec> methods;
  for (RegistrationMethod m : {RegistrationMethod::kIcp, RegistrationMethod::kGicp, RegistrationMethod::kNicp,
                               RegistrationMethod::kNdt}) {
    RegistrationSettings s = study_workcell_settings(m);
    if (m == RegistrationMethod::kNdt) {
      // The study did not run NDT. Room-scale cells, coarse to fine (Magnusson 2009, sec. 6.3).
      s.ndt.search_neighbours = false;
      for (double cell_m : {0.4, 0.2, 0.1}) {
        ScheduleLevel level;
        level.ndt_resolution_m = cell_m;
        s.schedule.push_back(level);
      }
      s.ndt.resolution_m = 0.1;
    }
    methods.push_back(MethodSpec{to_string(m), s, std::nullopt});
  }
  return methods;
}

CorrectnessThresholds workcell_correctness() { return CorrectnessThresholds{0.01, 1.0}; }

namespace {

constexpr const char* kRecal = "recal";

struct WorkcellRow : WorldRegistration {
  std::string method;
  std::string verdict = "-";  // recal only: accepted / rejected: reason
};

struct CaseResult {
  WorkcellCase c;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  // T_reference_current
  std::vector<WorkcellRow> rows;                             // methods, then recal
};

double study_value(const WorkcellCase& c, const std::string& method, bool time) {
  if (method == "icp") return time ? c.study_ms_icp : c.study_mse_icp;
  if (method == "gicp") return time ? c.study_ms_gicp : c.study_mse_gicp;
  if (method == "nicp") return time ? c.study_ms_nicp : c.study_mse_nicp;
  return std::nan("");
}

CaseResult run_case(const WorkcellCase& c, const std::vector<MethodSpec>& methods, const ExperimentOptions& options,
                    int step) {
  sim::ScenarioSpec spec = sim::scenario_spec(c.scenario, "", options.seed);
  spec.scene = c.scene;
  const sim::ScenarioResult scenario = sim::run_scenario(sim::builtin_scene(c.scene), spec);
  CaseResult result;
  result.c = c;
  result.truth = scenario.T_reference_current;
  // The study's clouds: both frames in the world frame of the calibration as it was (the camera did not move, so
  // the current recording's calibration is the reference's).
  const Calibration& calibration = scenario.reference.calibration;
  const Eigen::Isometry3d& T_world_camera = calibration.T_world_camera;
  const Frame& reference_frame = scenario.reference.frames.front().frame;
  const Frame& current_frame = scenario.current.frames.front().frame;
  const Eigen::Isometry3d truth_world = expressed_in(T_world_camera, scenario.T_reference_current);
  const CorrectnessThresholds ok = workcell_correctness();
  // Normals and GICP covariances once; the other methods ignore what they do not use.
  const PointCloud target = study_world_cloud(reference_frame, calibration, true, step);
  const PointCloud source = study_world_cloud(current_frame, scenario.current.calibration, true, step);
  for (const MethodSpec& method : methods) {
    WorkcellRow row;
    static_cast<WorldRegistration&>(row) =
        register_in_world(method, source, target, T_world_camera, scenario.T_reference_current, ok);
    row.method = method.name;
    result.rows.push_back(row);
  }
  // recal's pipeline on the same frames, as a user runs it: reference model once, then one recalibration.
  const auto model =
      std::make_shared<const ReferenceModel>(calibration, frames_of(scenario.reference), ReferenceOptions{});
  RecalibrationOptions recal_options;  // auto mode, keypoints, one thread
  const Recalibrator recalibrator(model, recal_options);
  const double cpu_start = thread_cpu_ms();
  const RecalibrationResult r = recalibrator.recalibrate(current_frame);
  WorkcellRow row;
  row.cpu_ms = thread_cpu_ms() - cpu_start;
  row.wall_ms = r.timings.total_ms;
  row.method = kRecal;
  row.status = to_string(r.fine.status);
  row.iterations = r.fine.iterations;
  row.error = pose_error(r.T_reference_current, scenario.T_reference_current);
  const Eigen::Isometry3d T_world = expressed_in(T_world_camera, r.T_reference_current);
  row.mse_m2 = nearest_neighbour_mse_m2(source, target, T_world, 0.5);
  row.error.max_displacement_m = pose_error(T_world, truth_world, &source).max_displacement_m;
  row.correct = is_correct(row.error, ok);
  row.verdict = r.accepted ? "accepted (" + to_string(r.mode) + ")" : "rejected: " + to_string(r.reason);
  row.source_points = source.size();
  row.target_points = target.size();
  result.rows.push_back(row);
  return result;
}

plot::Figure workcell_figure(const std::vector<CaseResult>& results, const CorrectnessThresholds& ok) {
  plot::Figure figure;
  figure.title = "Work cell (study 4.2): the bench pushed by hand";
  figure.panel_height_px = 300;
  plot::Panel mse, translation, rotation, time;
  mse.title = "Study's MSE (eq. 32, pairs within 0.5 m)";
  mse.y_label = "MSE [m^2]";
  mse.y_floor = 1e-9;
  translation.title = "True camera translation error";
  translation.y_label = "[m]";
  translation.y_floor = 1e-5;
  translation.reference_lines.push_back({ok.translation_m, "1 cm"});
  rotation.title = "True camera rotation error";
  rotation.y_label = "[deg]";
  rotation.y_floor = 1e-3;
  rotation.reference_lines.push_back({ok.rotation_deg, "1 deg"});
  time.title = "Time (CPU of one thread)";
  time.y_label = "[ms]";
  for (plot::Panel* p : {&mse, &translation, &rotation, &time}) {
    p->x_label = results.size() == 5 ? "case: 1 full, 2 no people, 3 no floor, 4 table only, 5 filled bench" : "case";
    p->y_scale = plot::Scale::kLog10;
    p->x_min = 0.5;
    p->x_max = static_cast<double>(results.size()) + 0.5;
  }
  figure.panels = {mse, translation, rotation, time};
  if (results.empty()) return figure;
  const std::size_t methods = results.front().rows.size();
  // recal's rows split by verdict (a rejected result is where the pipeline stopped, not a pose it reports); the
  // last series index is recal rejected.
  for (std::size_t series = 0; series <= methods; ++series) {
    const std::size_t m = std::min(series, methods - 1);
    const bool rejected_series = series == methods;
    plot::Series s;
    const bool is_recal = m + 1 == methods;
    s.label = results.front().rows[m].method + (is_recal ? (rejected_series ? ", rejected" : ", accepted") : "");
    s.line = plot::LineStyle::kNone;
    s.marker_every = 1;
    plot::Series st = s, sr = s, sc = s;
    for (std::size_t i = 0; i < results.size(); ++i) {
      const WorkcellRow& row = results[i].rows[m];
      if (is_recal && (row.verdict.rfind("rejected", 0) == 0) != rejected_series) continue;
      const double x = static_cast<double>(i + 1);
      s.x.push_back(x);
      s.y.push_back(row.mse_m2);
      st.x.push_back(x);
      st.y.push_back(row.error.translation_m);
      sr.x.push_back(x);
      sr.y.push_back(row.error.rotation_deg);
      sc.x.push_back(x);
      sc.y.push_back(row.cpu_ms);
    }
    figure.panels[0].series.push_back(s);
    figure.panels[1].series.push_back(st);
    figure.panels[2].series.push_back(sr);
    figure.panels[3].series.push_back(sc);
  }
  return figure;
}

std::string workcell_markdown(const std::vector<CaseResult>& results, const ExperimentOptions& options, int step) {
  std::string md = "# workcell: the study's Tables 3-6 on the simulated empty table\n\n";
  md += "The empty table (and, not in the study, the filled bench) pushed by hand (8 cm along, 4 cm across, 4 deg); "
        "the current frame (source) registered onto the reference frame (target) in the world frame of the "
        "calibration, from the identity, with the study's phase-2 parameters (0.5 m gate; stop on 1e-7 m^2, "
        "0.1 deg or 100 iterations). Dense clouds: " +
        (step == 1 ? std::string("every valid pixel, as in the study")
                   : "every " + std::to_string(step) + ". pixel in each direction") +
        ". MSE: the study's eq. (32) over the source points with a "
        "target point within 0.5 m. Error: the camera pose the registration implies (T_reference_current) against "
        "the simulator's truth. Time: CPU time of the one thread that ran it. `recal`: the automatic pipeline "
        "(Recalibrator, auto mode, IR keypoints, one thread) on the same frames, no hand cutting; its time is the "
        "recalibration only (the reference model is built once at calibration time).\n\n";
  md += "Correct: within " + mm_text(workcell_correctness().translation_m, 0) + " mm and " +
        fixed_text(workcell_correctness().rotation_deg, 0) + " deg. Seed " + std::to_string(options.seed) +
        (options.quick ? ", quick grid" : "") + ".\n\n";
  for (const CaseResult& r : results) {
    md += "## " + r.c.title + "\n\nTrue motion of the camera relative to the bench: " +
          mm_text(r.truth.translation().norm(), 1) + " mm, " + fixed_text(rad_to_deg(rotation_angle_rad(r.truth)), 2) +
          " deg; clouds of " + std::to_string(r.rows.front().source_points) + " / " +
          std::to_string(r.rows.front().target_points) + " points.\n\n";
    std::vector<std::vector<std::string>> rows;
    for (const WorkcellRow& row : r.rows) {
      rows.push_back({row.method, scientific_text(row.mse_m2, 3),
                      r.c.in_study ? scientific_text(study_value(r.c, row.method, false), 3) : "-",
                      mm_text(row.error.translation_m, 1), fixed_text(row.error.rotation_deg, 3),
                      row.correct ? "yes" : "**no**", fixed_text(row.cpu_ms, 0),
                      r.c.in_study ? fixed_text(study_value(r.c, row.method, true), 0) : "-",
                      row.status + " (" + std::to_string(row.iterations) + " it.)", row.verdict});
    }
    md += markdown_table({"method", "MSE [m^2]", "study MSE", "t error [mm]", "R error [deg]", "correct",
                          "time [ms]", "study time [ms]", "stop", "recal verdict"},
                         rows);
    md += "\n";
  }
  md += "![workcell](workcell.png)\n";
  return md;
}

}  // namespace

ExperimentOutput run_workcell(const ExperimentOptions& options, const std::filesystem::path& directory) {
  const std::vector<WorkcellCase> cases = workcell_cases(options.quick);
  const std::vector<MethodSpec> methods = workcell_methods();
  const int step = options.quick ? 8 : 1;
  ProgressTracker progress(options.progress, "workcell", cases.size());
  progress.start_stage("ICP, GICP, NICP, NDT and recal per case");
  std::vector<CaseResult> results(cases.size());
  run_cases(cases.size(), options.num_threads, progress,
            [&](std::size_t i) { results[i] = run_case(cases[i], methods, options, step); });

  ExperimentOutput output;
  output.directory = directory;
  CsvTable csv;
  csv.header = {"case",          "title",       "method",         "status",         "iterations",
                "mse_m2",        "study_mse_m2", "translation_error_m", "rotation_error_deg", "max_displacement_m",
                "correct",       "cpu_ms",      "wall_ms",        "study_ms",       "source_points",
                "target_points", "verdict"};
  for (const CaseResult& r : results) {
    for (const WorkcellRow& row : r.rows) {
      csv.add_row({r.c.scenario, r.c.title, row.method, row.status, std::to_string(row.iterations),
                   csv_number(row.mse_m2), csv_number(r.c.in_study ? study_value(r.c, row.method, false) : NAN),
                   csv_number(row.error.translation_m), csv_number(row.error.rotation_deg),
                   csv_number(row.error.max_displacement_m), row.correct ? "1" : "0", csv_number(row.cpu_ms),
                   csv_number(row.wall_ms), csv_number(r.c.in_study ? study_value(r.c, row.method, true) : NAN),
                   std::to_string(row.source_points), std::to_string(row.target_points), row.verdict});
      ++output.cases;
    }
  }
  write_csv(csv, directory / "workcell.csv");
  output.files.push_back(directory / "workcell.csv");
  plot::write_figure_png(workcell_figure(results, workcell_correctness()), directory / "workcell.png");
  output.files.push_back(directory / "workcell.png");
  write_text_file(directory / "summary.md", workcell_markdown(results, options, step));
  output.summary = directory / "summary.md";
  output.files.push_back(output.summary);
  return output;
}

}  // namespace recal::experiments
