// recal-peers: PCL, Open3D and recal registration side by side on the same clouds, with the same correspondence
// gate, iteration budget and initial guess, one thread each. Prints one table per case and budget mode and writes
// CSV / markdown. See docs/PEERS.md; ./scripts/bench-peers.sh builds and runs it.
#include <omp.h>
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "peer_cases.hpp"
#include "peer_report.hpp"
#include "recal/core/pose.hpp"

namespace recal::peers {
namespace {

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream s(list);
  for (std::string item; std::getline(s, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Threads of this process now (from /proc): 1 shows that no library started worker threads.
int process_threads() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  }
  return -1;
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// Rows of one counterpart sit together: recal's reference first, then its other rows, then PCL, then Open3D.
int sort_key(const PeerMethod& method) {
  static const std::vector<std::string> counterparts = {"icp", "nicp", "gicp", "ndt", "symmetric"};
  const auto found = std::find(counterparts.begin(), counterparts.end(), method.counterpart());
  const int library = method.reference() ? 0 : method.library() == "recal" ? 1 : method.library() == "PCL" ? 2 : 3;
  return static_cast<int>(found - counterparts.begin()) * 4 + library;
}

ResultRow summarise(const std::string& mode, const PeerCase& peer_case, const PeerMethod& method,
                    const std::vector<PeerRun>& runs, int iterations) {
  ResultRow row;
  row.mode = mode;
  row.case_name = peer_case.name;
  row.source_points = peer_case.source.size();
  row.target_points = peer_case.target.size();
  row.library = method.library();
  row.method = method.name();
  row.counterpart = method.counterpart();
  row.reference = method.reference();
  row.iterations = iterations;
  row.repetitions = static_cast<int>(runs.size());
  std::vector<double> cpu, wall;
  for (const PeerRun& run : runs) {
    cpu.push_back(run.cpu_ms);
    wall.push_back(run.wall_ms);
  }
  row.cpu_ms_median = median(cpu);
  row.cpu_ms_min = *std::min_element(cpu.begin(), cpu.end());
  row.wall_ms_median = median(wall);
  // Every library is deterministic here (one thread, no sampling): the first run's pose stands for all.
  const Eigen::Isometry3d& estimate = runs.front().T_target_source;
  row.translation_error_mm = 1e3 * translation_distance_m(estimate, peer_case.truth_T_target_source);
  row.rotation_error_deg = rad_to_deg(rotation_distance_rad(estimate, peer_case.truth_T_target_source));
  return row;
}

int run(int argc, char** argv) {
  CLI::App app{"recal-peers: PCL, Open3D and recal registration on the same clouds, one thread each"};
  std::string cases_list, libraries_list = "recal,pcl,open3d", methods_list = "icp,nicp,gicp,ndt,symmetric", mode = "both", csv_path, markdown_path;
  int repetitions = 5;
  RunBudget budget;
  const char* env_data = std::getenv("RECAL_SHARED_DATA");
  std::string shared_data = env_data ? env_data : RECAL_SHARED_DATA_DEFAULT;
  std::string all_cases;
  for (const std::string& name : all_case_names()) all_cases += (all_cases.empty() ? "" : ",") + name;
  cases_list = all_cases;
  app.add_option("--cases", cases_list, "comma-separated cases: " + all_cases)->capture_default_str();
  app.add_option("--libraries", libraries_list, "comma-separated: recal, pcl, open3d")->capture_default_str();
  app.add_option("--methods", methods_list, "comma-separated recal counterparts: icp, nicp, gicp, ndt, symmetric")
      ->capture_default_str();
  app.add_option("--mode", mode, "fixed (exactly --max-iterations each), converged (each library's own stop "
                                 "test), or both")
      ->check(CLI::IsMember({"fixed", "converged", "both"}))
      ->capture_default_str();
  app.add_option("--repetitions", repetitions, "timed runs per method (the median is reported)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--max-iterations", budget.max_iterations, "iteration budget")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_option("--translation-epsilon", budget.translation_epsilon_m, "converged mode: update translation [m]")
      ->capture_default_str();
  app.add_option("--rotation-epsilon-deg", budget.rotation_epsilon_deg, "converged mode: update rotation [deg]")
      ->capture_default_str();
  double ndt_resolution_m = 0;
  app.add_option("--ndt-resolution", ndt_resolution_m, "NDT cell edge [m] for every case (default: the case's)");
  app.add_option("--shared-data", shared_data, "root of the shared datasets (RECAL_SHARED_DATA)")
      ->capture_default_str();
  app.add_option("--csv", csv_path, "write every row as CSV here");
  app.add_option("--markdown", markdown_path, "write the tables as markdown here");
  std::string report_path;
  app.add_option("--report", report_path, "run nothing: print the tables of a CSV this program wrote (and write "
                                          "--csv / --markdown from it)");
  CLI11_PARSE(app, argc, argv);
  if (!report_path.empty()) {
    const std::vector<ResultRow> rows = read_csv(report_path);
    write_tables(std::cout, rows, false);
    if (!csv_path.empty()) write_csv(csv_path, rows);
    if (!markdown_path.empty()) {
      std::ofstream out(markdown_path);
      write_tables(out, rows, true);
    }
    return 0;
  }

  // One thread everywhere: OpenMP (Open3D, and recal's num_threads = 1 anyway) and TBB (linked by Open3D).
  omp_set_num_threads(1);
  const tbb::global_control tbb_threads(tbb::global_control::max_allowed_parallelism, 1);

  const std::vector<std::string> libraries = split(libraries_list);
  auto wanted = [&](const std::string& library) {
    return std::find(libraries.begin(), libraries.end(), library) != libraries.end();
  };
  PeerMethods methods;
  auto add = [&methods](PeerMethods more) {
    for (auto& method : more) methods.push_back(std::move(method));
  };
  if (wanted("recal")) add(make_recal_methods());
  if (wanted("pcl")) add(make_pcl_methods());
  if (wanted("open3d")) add(make_open3d_methods());
  const std::vector<std::string> counterparts = split(methods_list);
  methods.erase(std::remove_if(methods.begin(), methods.end(),
                               [&](const auto& method) {
                                 return std::find(counterparts.begin(), counterparts.end(),
                                                  method->counterpart()) == counterparts.end();
                               }),
                methods.end());
  std::stable_sort(methods.begin(), methods.end(),
                   [](const auto& a, const auto& b) { return sort_key(*a) < sort_key(*b); });
  std::vector<std::string> modes = mode == "both" ? std::vector<std::string>{"fixed", "converged"}
                                                  : std::vector<std::string>{mode};

  std::cout << "recal-peers: " << repetitions << " repetitions, " << budget.max_iterations
            << " iterations at most; OMP threads " << omp_get_max_threads() << "; load average " << load_average()
            << "\n\n";
  std::vector<ResultRow> rows;
  for (const std::string& case_name : split(cases_list)) {
    PeerCase peer_case = make_case(case_name, shared_data);
    if (ndt_resolution_m > 0) peer_case.ndt_resolution_m = ndt_resolution_m;
    std::vector<PeerMethod*> active;
    for (auto& method : methods) {
      if (!method->applies(peer_case)) continue;
      method->prepare(peer_case);
      active.push_back(method.get());
    }
    for (const std::string& m : modes) {
      RunBudget mode_budget = budget;
      mode_budget.fixed = m == "fixed";
      // Repetitions interleave the methods, so that a change of machine load spreads over all of them.
      std::map<PeerMethod*, std::vector<PeerRun>> runs;
      std::map<PeerMethod*, std::string> failures;
      for (int r = 0; r < repetitions; ++r) {
        for (PeerMethod* method : active) {
          if (failures.count(method)) continue;
          try {
            runs[method].push_back(method->run(peer_case, mode_budget));
          } catch (const std::exception& e) {
            failures[method] = e.what();
          }
        }
      }
      std::vector<ResultRow> case_rows;
      for (PeerMethod* method : active) {
        if (failures.count(method)) {
          std::cerr << "recal-peers: " << method->library() << " " << method->name() << " failed on " << case_name
                    << ": " << failures[method] << "\n";
          continue;
        }
        int iterations = runs[method].front().iterations;
        if (iterations < 0) iterations = method->count_iterations(peer_case, mode_budget);
        case_rows.push_back(summarise(m, peer_case, *method, runs[method], iterations));
      }
      fill_ratios(case_rows);
      write_tables(std::cout, case_rows, false);
      std::cout.flush();
      rows.insert(rows.end(), case_rows.begin(), case_rows.end());
    }
  }
  std::cout << "load average at the end " << load_average() << "; threads in the process " << process_threads()
            << "\n";
  if (!csv_path.empty()) write_csv(csv_path, rows);
  if (!markdown_path.empty()) {
    std::ofstream out(markdown_path);
    write_tables(out, rows, true);
  }
  return 0;
}

}  // namespace
}  // namespace recal::peers

int main(int argc, char** argv) {
  try {
    return recal::peers::run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
}
