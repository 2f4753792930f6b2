#include "sweep_summary.hpp"

#include <algorithm>
#include <cmath>

#include "recal/lab/report.hpp"

namespace recal::experiments {

namespace {

std::string value_text(double v, const std::string& unit) {
  return unit == "m" ? fixed_text(v, 2) + " m" : fixed_text(v, 0) + " deg";
}

std::size_t count_correct(const MethodSweep& m) {
  return static_cast<std::size_t>(std::count(m.correct.begin(), m.correct.end(), true));
}

std::string up_to_text(const SweepSummary& s, const MethodSweep& m) {
  const int last = correct_from_start(m.correct);
  if (last < 0) return "none";
  if (last + 1 == static_cast<int>(m.correct.size())) return "whole range";
  return "to " + value_text(s.values[static_cast<std::size_t>(last)], s.unit);
}

std::string run_text(const SweepSummary& s, const MethodSweep& m) {
  const auto [a, b] = longest_correct_run(m.correct);
  if (a < 0) return "none";
  return value_text(s.values[static_cast<std::size_t>(a)], s.unit) + " - " +
         value_text(s.values[static_cast<std::size_t>(b)], s.unit);
}

// "81/81, whole range" style overview cell.
std::string overview_cell(const SweepSummary& s, const MethodSweep& m) {
  return std::to_string(count_correct(m)) + "/" + std::to_string(m.correct.size()) + ", " + up_to_text(s, m);
}

std::string overview_table(const std::vector<SweepSummary>& sweeps, bool primary) {
  std::vector<std::string> header = {"test"};
  for (const MethodSweep& m : sweeps.front().methods) header.push_back(m.method);
  std::vector<std::vector<std::string>> rows;
  for (const SweepSummary& s : sweeps) {
    if (s.primary != primary) continue;
    std::vector<std::string> row = {s.title};
    for (const MethodSweep& m : s.methods) row.push_back(overview_cell(s, m));
    rows.push_back(row);
  }
  return markdown_table(header, rows);
}

const MethodSweep* find_method(const SweepSummary& s, const std::string& name) {
  for (const MethodSweep& m : s.methods) {
    if (m.method == name) return &m;
  }
  return nullptr;
}

std::string study_table(const std::vector<SweepSummary>& sweeps) {
  std::vector<std::vector<std::string>> rows;
  for (const SweepSummary& s : sweeps) {
    if (!s.primary) continue;
    std::vector<std::string> row = {s.title};
    const std::pair<const char*, std::string> columns[] = {
        {"icp", s.test.study_icp}, {"nicp", s.test.study_nicp}, {"gicp", s.test.study_gicp}};
    for (const auto& [name, study] : columns) {
      const MethodSweep* m = find_method(s, name);
      row.push_back(study);
      row.push_back(m ? up_to_text(s, *m) + " (" + run_text(s, *m) + ")" : "-");
    }
    rows.push_back(row);
  }
  return markdown_table({"test", "ICP study", "ICP recal", "NICP study", "NICP recal", "GICP study", "GICP recal"},
                        rows);
}

std::vector<double> correct_mse(const MethodSweep& m) {
  std::vector<double> good;
  for (std::size_t i = 0; i < m.correct.size(); ++i) {
    if (m.correct[i]) good.push_back(m.mse_m2[i]);
  }
  return good;
}

std::string detail_table(const SweepSummary& s) {
  std::vector<std::vector<std::string>> rows;
  for (const MethodSweep& m : s.methods) {
    rows.push_back({m.method, std::to_string(count_correct(m)) + "/" + std::to_string(m.correct.size()),
                    up_to_text(s, m), run_text(s, m), scientific_text(median(correct_mse(m))),
                    fixed_text(median(m.time_ms), 2)});
  }
  return markdown_table({"method", "correct", "correct from 0", "longest correct run", "median MSE when correct [m^2]",
                         "median time [ms]"},
                        rows);
}

}  // namespace

CsvTable bunny_sweep_summary_csv(const std::vector<SweepSummary>& sweeps) {
  CsvTable t;
  t.header = {"test",           "test_name",        "rotation_axis",        "method",
              "unit",           "cases",            "correct",              "correct_from_zero_to",
              "longest_run_from", "longest_run_to", "median_mse_correct_m2", "median_time_ms"};
  for (const SweepSummary& s : sweeps) {
    for (const MethodSweep& m : s.methods) {
      const int last = correct_from_start(m.correct);
      const auto [a, b] = longest_correct_run(m.correct);
      auto value_at = [&](int i) { return i < 0 ? std::string() : csv_number(s.values[static_cast<std::size_t>(i)]); };
      const double mse = median(correct_mse(m));
      t.add_row({std::to_string(s.test.number), s.test.name, s.axis, m.method, s.unit, std::to_string(m.correct.size()),
                 std::to_string(count_correct(m)), value_at(last), value_at(a), value_at(b),
                 std::isnan(mse) ? std::string() : csv_number(mse), csv_number(median(m.time_ms))});
    }
  }
  return t;
}

std::string bunny_sweep_markdown(const std::vector<SweepSummary>& sweeps, const SweepSummaryContext& context) {
  std::string md = "# bunny-sweep: the study's Table 2 on the Stanford bunny\n\n";
  md += "Source: PCL's `bunny.pcd` (" + std::to_string(context.num_points) +
        " points); target: the same cloud moved by the listed motion (p' = R p + t, rotation about the file's "
        "origin); every registration starts from the identity. ICP, NICP, GICP and NDT use the study's phase-1 "
        "parameters (no rejection; stop on a step below 3.16e-4 m and 0.5 deg, or 1000 iterations); NDT runs "
        "coarse to fine over 20, 10 and 3 cm cells; global+fine is FPFH + RANSAC (6 mm voxel) followed by GICP "
        "gated at 18 mm. MSE is eq. (32) over every bunny point and its nearest target point. A registration is "
        "correct within " +
        fixed_text(context.correctness.translation_m * 100, 1) + " cm and " +
        fixed_text(context.correctness.rotation_deg, 1) + " deg of the applied motion.\n\n";
  md += std::string("Run: ") + (context.quick ? "quick grid" : "full grid") + ", seed " +
        std::to_string(context.seed) + ", " + std::to_string(context.num_threads) +
        " case thread(s) (each registration on one thread; times are per registration).\n\n";
  md += "## Correct registrations per test (rotations about z)\n\n";
  md += "Each cell: correct cases / cases, and how far from 0 every case is correct.\n\n";
  md += overview_table(sweeps, true);
  md += "\n## Beside the study\n\n";
  md += "The study's ranges are read from its text on figures 35-41 (judged by MSE); recal's: correct from 0 "
        "(longest correct run).\n\n";
  md += study_table(sweeps);
  if (std::any_of(sweeps.begin(), sweeps.end(), [](const SweepSummary& s) { return !s.primary; })) {
    md += "\n## Robustness: the rotation tests about y\n\n";
    md += overview_table(sweeps, false);
  }
  md += "\n## Per test\n";
  for (const SweepSummary& s : sweeps) {
    md += "\n### " + s.title + "\n\n![" + s.title + "](" + s.plot_file + ")\n\n";
    md += detail_table(s);
  }
  return md;
}

}  // namespace recal::experiments
