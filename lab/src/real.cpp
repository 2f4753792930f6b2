#include <cmath>

#include "bunny_common.hpp"
#include "case_runner.hpp"
#include "error_figure.hpp"
#include "rgbd_pairs.hpp"
#include "recal/core/pose.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/plot.hpp"
#include "recal/lab/real_data.hpp"
#include "recal/lab/report.hpp"

namespace recal::experiments {

Eigen::Isometry3d bun0_to_bun4_ground_truth() {
  Eigen::Matrix4d M;
  M << 0.825336, 0, -0.564642, 0.037267,  //
      0, 1, 0, 0,                          //
      0.564642, 0, 0.825336, 0.038325,     //
      0, 0, 0, 1;
  // Printed with six digits: snap the rotation back onto SO(3).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = nearest_rotation(M.topLeftCorner<3, 3>());
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

namespace {

// One registration problem with a known answer.
struct RealPair {
  std::string dataset;  // folder under the data directory
  std::string name;     // "bun0 -> bun4"
  PointCloud source, target;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  // T_target_source
  Viewpoints viewpoints;
  CorrectnessThresholds correctness;
  std::string note;  // how good the truth itself is
};

RealPair bunny_pair(const ExperimentOptions& options) {
  RealPair pair;
  pair.dataset = "pcl_bunny";
  pair.name = "bun0 -> bun4";
  pair.source = load_bunny_scan(options.data_dir, "bun0.pcd");
  pair.target = load_bunny_scan(options.data_dir, "bun4.pcd");
  pair.truth = bun0_to_bun4_ground_truth();
  pair.viewpoints = {kBunnyScannerViewpoint, kBunnyScannerViewpoint};
  // The stated truth is itself only good to a degree or two (ICP started on it settles 1-5 degrees away,
  // docs/GLOBAL_REGISTRATION.md), so "correct" here is within 1 cm and 3 degrees of it.
  pair.correctness = {0.01, 3.0};
  pair.note = "ground truth from PCL's test suite (SOURCE.md), good to about 1-2 deg";
  return pair;
}

// Every method from the identity, every method from the global pose, and recal's global+fine.
std::vector<MethodSpec> real_methods(std::uint64_t seed) {
  std::vector<MethodSpec> base = bunny_methods(seed);
  const MethodSpec global_fine = base.back();
  base.pop_back();
  std::vector<MethodSpec> methods = base;
  for (const MethodSpec& m : base) {
    MethodSpec from_global = m;
    from_global.name = "global+" + m.name;
    from_global.global = global_fine.global;
    methods.push_back(from_global);
  }
  methods.push_back(global_fine);
  for (MethodSpec& m : methods) m.fine.keep_trace = true;
  return methods;
}

plot::Figure trace_figure(const RealPair& pair, const std::vector<MethodSpec>& methods,
                          const std::vector<JudgedOutcome>& results) {
  ErrorFigure f = make_error_figure(pair.dataset + ": " + pair.name + " (fine stage, by iteration)",
                                    "MSE of the pairs used in each iteration", "iteration", pair.correctness);
  for (std::size_t m = 0; m < methods.size(); ++m) {
    std::vector<double> x, mse, translation, rotation;
    for (const IterationRecord& it : results[m].outcome.trace) {
      const PoseError e = pose_error(it.T_target_source, pair.truth);
      x.push_back(it.iteration);
      mse.push_back(it.mse_m2);
      translation.push_back(e.translation_m);
      rotation.push_back(e.rotation_deg);
    }
    // From the identity: solid; from the global pose: dashed.
    f.add(methods[m].name, x, mse, translation, rotation,
          methods[m].global ? plot::LineStyle::kDashed : plot::LineStyle::kSolid);
  }
  return f.figure;
}

std::string file_stem(const RealPair& pair) {
  std::string stem = pair.dataset + "_" + pair.name;
  std::string out;
  for (char c : stem) {
    if (c == ' ' || c == '>' || c == '-') {
      if (!out.empty() && out.back() != '_') out += '_';
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

ExperimentOutput run_real(const ExperimentOptions& options, const std::filesystem::path& directory) {
  std::vector<RealPair> pairs;
  pairs.push_back(bunny_pair(options));
  const std::vector<MethodSpec> methods = real_methods(options.seed);

  ProgressTracker progress(options.progress, "real", pairs.size() * methods.size() + rgbd_case_count(options.quick));
  ExperimentOutput output;
  output.directory = directory;
  CsvTable csv;
  csv.header = {"dataset",  "pair",          "method",  "start",    "status",
                "criterion", "iterations",   "correspondences", "mse_m2",  "translation_error_m",
                "rotation_error_deg", "max_displacement_m", "correct", "fitness", "time_ms", "global_status"};
  CsvTable trace_csv;
  trace_csv.header = {"dataset", "pair", "method", "iteration", "correspondences", "mse_m2",
                      "translation_error_m", "rotation_error_deg"};
  std::string md = "# real: scans with ground truth\n\n";
  md += "Every method from the identity (the study's phase-1 parameters: no rejection, 3.16e-4 m / 0.5 deg / 1000 "
        "iterations), the same methods started from the global (FPFH + RANSAC) pose, and recal's global+fine (FPFH "
        "+ RANSAC at 6 mm, then GICP gated at 18 mm). Seed " +
        std::to_string(options.seed) + ".\n";

  for (const RealPair& pair : pairs) {
    progress.start_stage(pair.dataset + ": " + pair.name);
    std::vector<JudgedOutcome> results(methods.size());
    run_cases(methods.size(), options.num_threads, progress, [&](std::size_t m) {
      results[m] = run_and_judge(methods[m], pair.source, pair.target, Eigen::Isometry3d::Identity(),
                                 pair.viewpoints, pair.truth, pair.correctness);
    });
    output.cases += methods.size();

    std::vector<std::vector<std::string>> rows;
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const JudgedOutcome& r = results[m];
      const std::string start = methods[m].global ? "global" : "identity";
      const std::string global_status = r.outcome.global_status ? to_string(*r.outcome.global_status) : "-";
      csv.add_row({pair.dataset, pair.name, methods[m].name, start, to_string(r.outcome.status),
                   to_string(r.outcome.criterion), std::to_string(r.outcome.iterations),
                   std::to_string(r.outcome.num_correspondences), csv_number(r.outcome.mse_m2),
                   csv_number(r.error.translation_m), csv_number(r.error.rotation_deg),
                   csv_number(r.error.max_displacement_m), r.correct ? "1" : "0", csv_number(r.outcome.fitness),
                   csv_number(r.outcome.time_ms), global_status});
      for (const IterationRecord& it : r.outcome.trace) {
        const PoseError e = pose_error(it.T_target_source, pair.truth);
        trace_csv.add_row({pair.dataset, pair.name, methods[m].name, std::to_string(it.iteration),
                           std::to_string(it.num_correspondences), csv_number(it.mse_m2), csv_number(e.translation_m),
                           csv_number(e.rotation_deg)});
      }
      rows.push_back({methods[m].name, start, r.correct ? "yes" : "no", fixed_text(r.error.translation_m * 1000, 1),
                      fixed_text(r.error.rotation_deg, 2), fixed_text(r.error.max_displacement_m * 1000, 1),
                      scientific_text(r.outcome.mse_m2), std::to_string(r.outcome.iterations),
                      to_string(r.outcome.status), fixed_text(r.outcome.time_ms, 2)});
    }
    const std::string plot_file = file_stem(pair) + ".png";
    plot::write_figure_png(trace_figure(pair, methods, results), directory / plot_file);
    output.files.push_back(directory / plot_file);

    md += "\n## " + pair.dataset + ": " + pair.name + "\n\n";
    md += std::to_string(pair.source.size()) + " -> " + std::to_string(pair.target.size()) + " points; " + pair.note +
          "; correct within " + fixed_text(pair.correctness.translation_m * 100, 1) + " cm and " +
          fixed_text(pair.correctness.rotation_deg, 1) + " deg.\n\n";
    md += markdown_table({"method", "start", "correct", "translation error [mm]", "rotation error [deg]",
                          "max displacement [mm]", "MSE [m^2]", "iterations", "status", "time [ms]"},
                         rows);
    md += "\n![" + pair.name + "](" + plot_file + ")\n";
  }
  const RgbdSection rgbd = run_rgbd_pairs(options, directory, progress);
  md += rgbd.markdown;
  output.files.insert(output.files.end(), rgbd.files.begin(), rgbd.files.end());
  output.cases += rgbd.cases;

  write_csv(csv, directory / "real.csv");
  output.files.push_back(directory / "real.csv");
  write_csv(trace_csv, directory / "real_trace.csv");
  output.files.push_back(directory / "real_trace.csv");
  write_text_file(directory / "summary.md", md);
  output.summary = directory / "summary.md";
  output.files.push_back(output.summary);
  return output;
}

}  // namespace recal::experiments
