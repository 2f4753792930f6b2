#include "recal/lab/bunny_sweep.hpp"

#include <cmath>

#include "bunny_common.hpp"
#include "case_runner.hpp"
#include "error_figure.hpp"
#include "recal/core/pose.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/plot.hpp"
#include "recal/lab/report.hpp"
#include "recal/registration/global_registration.hpp"
#include "sweep_summary.hpp"

namespace recal::experiments {

std::vector<SweepTest> bunny_sweep_tests() {
  using V = Eigen::Vector3d;
  const V none = V::Zero();
  // The study's findings per test, from its text on figures 35-41 (4.1.2).
  return {
      {1, SweepKind::kTranslation, V(1, 0, 0), none, "translation x", "to 0.5 m", "to 0.25 m", "whole range"},
      {2, SweepKind::kTranslation, V(1, 1, 0), none, "translation x+y", "to 0.3 m", "to 0.2 m", "whole range"},
      {3, SweepKind::kTranslation, V(1, 1, 1), none, "translation x+y+z", "to 0.2 m", "to 0.2 m", "whole range"},
      {4, SweepKind::kRotation, none, none, "rotation", "5-70 deg", "to 20 deg", "to 20 deg"},
      {5, SweepKind::kRotation, none, V(0.5, 0, 0), "rotation + 0.5 m x", "5-20 deg", "fails", "to 25 deg"},
      {6, SweepKind::kRotation, none, V(0.5, 0.5, 0), "rotation + 0.5 m x+y", "to 3 deg", "fails", "to 20 deg"},
      {7, SweepKind::kRotation, none, V(0.5, 0.5, 0.5), "rotation + 0.5 m x+y+z", "to 1 deg", "fails", "to 25 deg"},
  };
}

std::vector<double> bunny_sweep_values(SweepKind kind, bool quick) {
  if (kind == SweepKind::kTranslation) {
    if (quick) return {0.0, 0.1, 0.5, 2.0, 4.0};
    std::vector<double> v;
    for (int i = 0; i <= 80; ++i) v.push_back(0.05 * i);
    return v;
  }
  if (quick) return {0.0, 5.0, 20.0, 45.0, 90.0};
  std::vector<double> v;
  for (int i = 0; i <= 90; ++i) v.push_back(i);
  return v;
}

std::vector<Eigen::Vector3d> bunny_sweep_rotation_axes() { return {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()}; }

Eigen::Isometry3d bunny_sweep_motion(const SweepTest& test, double value, const Eigen::Vector3d& rotation_axis) {
  if (test.kind == SweepKind::kTranslation) return make_pose(Eigen::Vector3d::UnitZ(), 0.0, value * test.direction);
  return make_pose(rotation_axis, deg_to_rad(value), test.translation_m);
}

std::vector<MethodSpec> bunny_sweep_methods() { return bunny_methods(1); }

CorrectnessThresholds bunny_correctness() { return CorrectnessThresholds{0.01, 1.0}; }

namespace {

std::string axis_name(const Eigen::Vector3d& axis) {
  if (axis.isApprox(Eigen::Vector3d::UnitX())) return "x";
  if (axis.isApprox(Eigen::Vector3d::UnitY())) return "y";
  if (axis.isApprox(Eigen::Vector3d::UnitZ())) return "z";
  return "(" + fixed_text(axis.x(), 2) + "," + fixed_text(axis.y(), 2) + "," + fixed_text(axis.z(), 2) + ")";
}

// One line of the sweep: a test, and for rotation tests one axis.
struct SweepGroup {
  SweepTest test;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  bool primary = true;  // translation tests, and rotation tests about the primary axis
  std::vector<double> values;

  std::string axis_label() const { return test.kind == SweepKind::kRotation ? axis_name(axis) : "-"; }
  std::string title() const {
    std::string t = "Test " + std::to_string(test.number) + ": " + test.name;
    if (test.kind == SweepKind::kRotation) t += " (about " + axis_label() + ")";
    return t;
  }
  std::string file_stem() const {
    std::string stem = "test" + std::to_string(test.number) + "_" + test.name;
    if (test.kind == SweepKind::kRotation) stem += "_about_" + axis_label();
    for (char& c : stem) {
      if (c == ' ' || c == '+') c = '_';
    }
    std::string out;  // collapse runs of '_' and drop '.'
    for (char c : stem) {
      if (c == '.') continue;
      if (c == '_' && !out.empty() && out.back() == '_') continue;
      out += c;
    }
    return out;
  }
  std::string x_label() const {
    if (test.kind == SweepKind::kRotation) return "rotation about " + axis_label() + " [deg]";
    const std::string axes = test.direction.z() != 0 ? "x, y and z" : test.direction.y() != 0 ? "x and y" : "x";
    return "translation along " + axes + " [m each]";
  }
};

std::vector<SweepGroup> sweep_groups(bool quick) {
  std::vector<SweepGroup> groups;
  for (const SweepTest& test : bunny_sweep_tests()) {
    const std::vector<double> values = bunny_sweep_values(test.kind, quick);
    if (test.kind == SweepKind::kTranslation) {
      groups.push_back({test, Eigen::Vector3d::UnitZ(), true, values});
      continue;
    }
    const std::vector<Eigen::Vector3d> axes = bunny_sweep_rotation_axes();
    for (std::size_t a = 0; a < axes.size(); ++a) groups.push_back({test, axes[a], a == 0, values});
  }
  return groups;
}

plot::Figure sweep_figure(const SweepGroup& group, const std::vector<MethodSpec>& methods,
                          const std::vector<std::vector<JudgedOutcome>>& results, const CorrectnessThresholds& ok) {
  ErrorFigure f = make_error_figure("Bunny, " + group.title(), "MSE (study's eq. 32) after registration",
                                    group.x_label(), ok);
  for (std::size_t m = 0; m < methods.size(); ++m) {
    std::vector<double> mse, translation, rotation;
    for (std::size_t i = 0; i < group.values.size(); ++i) {
      const JudgedOutcome& r = results[i][m];
      mse.push_back(r.outcome.mse_m2);
      translation.push_back(r.error.translation_m);
      rotation.push_back(r.error.rotation_deg);
    }
    f.add(methods[m].name, group.values, mse, translation, rotation);
  }
  return f.figure;
}

}  // namespace

ExperimentOutput run_bunny_sweep(const ExperimentOptions& options, const std::filesystem::path& directory) {
  const PointCloud bunny = load_bunny_scan(options.data_dir, "bunny.pcd");
  const std::vector<MethodSpec> methods = bunny_methods(options.seed);
  const CorrectnessThresholds ok = bunny_correctness();
  const std::vector<SweepGroup> groups = sweep_groups(options.quick);

  std::size_t total = 0;
  for (const SweepGroup& g : groups) total += g.values.size();
  ProgressTracker progress(options.progress, "bunny-sweep", total);

  ExperimentOutput output;
  output.directory = directory;
  CsvTable csv;
  csv.header = {"test",       "test_name",   "rotation_axis", "value",         "unit",
                "tx_m",       "ty_m",        "tz_m",          "angle_deg",     "method",
                "status",     "criterion",   "iterations",    "correspondences", "mse_m2",   "translation_error_m",
                "rotation_error_deg", "max_displacement_m", "correct", "fitness", "time_ms",
                "global_status"};
  std::vector<SweepSummary> summaries;

  for (const SweepGroup& group : groups) {
    progress.start_stage(group.title());
    std::vector<std::vector<JudgedOutcome>> results(group.values.size(), std::vector<JudgedOutcome>(methods.size()));
    run_cases(group.values.size(), options.num_threads, progress, [&](std::size_t i) {
      const Eigen::Isometry3d T = bunny_sweep_motion(group.test, group.values[i], group.axis);
      const PointCloud target = transformed(bunny, T);
      // The copy was "scanned" by a scanner that moved with it.
      const Viewpoints viewpoints{kBunnyScannerViewpoint, (T * kBunnyScannerViewpoint.cast<double>()).cast<float>()};
      for (std::size_t m = 0; m < methods.size(); ++m) {
        results[i][m] = run_and_judge(methods[m], bunny, target, Eigen::Isometry3d::Identity(), viewpoints, T, ok);
      }
    });
    output.cases += group.values.size() * methods.size();

    SweepSummary summary;
    summary.title = group.title();
    summary.primary = group.primary;
    summary.axis = group.axis_label();
    summary.test = group.test;
    summary.unit = group.test.kind == SweepKind::kTranslation ? "m" : "deg";
    summary.values = group.values;
    for (std::size_t m = 0; m < methods.size(); ++m) {
      MethodSweep ms;
      ms.method = methods[m].name;
      for (std::size_t i = 0; i < group.values.size(); ++i) {
        const JudgedOutcome& r = results[i][m];
        const Eigen::Isometry3d T = bunny_sweep_motion(group.test, group.values[i], group.axis);
        ms.correct.push_back(r.correct);
        ms.mse_m2.push_back(r.outcome.mse_m2);
        ms.time_ms.push_back(r.outcome.time_ms);
        csv.add_row({std::to_string(group.test.number), group.test.name, group.axis_label(),
                     csv_number(group.values[i]), summary.unit, csv_number(T.translation().x()),
                     csv_number(T.translation().y()), csv_number(T.translation().z()),
                     csv_number(rad_to_deg(rotation_angle_rad(T))), methods[m].name, to_string(r.outcome.status),
                     to_string(r.outcome.criterion), std::to_string(r.outcome.iterations),
                     std::to_string(r.outcome.num_correspondences), csv_number(r.outcome.mse_m2), csv_number(r.error.translation_m),
                     csv_number(r.error.rotation_deg), csv_number(r.error.max_displacement_m),
                     r.correct ? "1" : "0", csv_number(r.outcome.fitness), csv_number(r.outcome.time_ms),
                     r.outcome.global_status ? to_string(*r.outcome.global_status) : "-"});
      }
      summary.methods.push_back(ms);
    }
    summary.plot_file = group.file_stem() + ".png";
    plot::write_figure_png(sweep_figure(group, methods, results, ok), directory / summary.plot_file);
    output.files.push_back(directory / summary.plot_file);
    summaries.push_back(summary);
  }

  write_csv(csv, directory / "bunny_sweep.csv");
  output.files.push_back(directory / "bunny_sweep.csv");
  write_csv(bunny_sweep_summary_csv(summaries), directory / "bunny_sweep_summary.csv");
  output.files.push_back(directory / "bunny_sweep_summary.csv");
  SweepSummaryContext context;
  context.quick = options.quick;
  context.num_threads = options.num_threads;
  context.seed = options.seed;
  context.correctness = ok;
  context.num_points = bunny.size();
  write_text_file(directory / "summary.md", bunny_sweep_markdown(summaries, context));
  output.summary = directory / "summary.md";
  output.files.push_back(output.summary);
  return output;
}

}  // namespace recal::experiments
