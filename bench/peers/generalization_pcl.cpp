// recal-generalization-pcl: PCL beside recal and Open3D on every family of `recal experiment generalization`. Reads
// the cases the experiment writes with `--export-cases DIR` (DIR/NNN/reference.ply, current.ply, case.json),
// registers each with PCL's multi-scale point-to-plane ICP and GICP from the identity (pcl_multi_scale.hpp), judges
// each pose as bench/peers/generalization_open3d.py judges Open3D's (within the case's tolerance of the truth) and
// writes one CSV row per case and method in that script's schema, so that its --from-csv renders one table:
//
//     OMP_NUM_THREADS=1 build-peers/bench/peers/recal-generalization-pcl CASES --csv pcl.csv
//     /usr/bin/python3 bench/peers/generalization_open3d.py --from-csv open3d.csv pcl.csv --recal RECAL.csv
//
// (RECAL.csv: the experiment's OUT/generalization/generalization.csv, for recal's columns.)
//
// One thread: PCL's registration classes are single-threaded; the time per case is the process CPU time of
// downsampling, normals, every scale's registration and the fitness (what the Open3D runner times).
#include <pcl/console/print.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pcl_multi_scale.hpp"
#include "peer_method.hpp"
#include "recal/core/pose.hpp"
#include "recal/io/point_cloud_io.hpp"

namespace recal::peers {
namespace {

namespace fs = std::filesystem;

struct ExportedCase {
  std::string family, id, expected;
  double max_translation_error_m = 0, max_rotation_error_deg = 0;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  ///< T_reference_current
  XyzCloud::Ptr reference, current;
};

XyzCloud::Ptr read_xyz(const fs::path& file) {
  const PointCloud cloud = read_ply(file);
  auto out = pcl::make_shared<XyzCloud>();
  out->reserve(cloud.size());
  for (const Eigen::Vector3f& p : cloud.points) out->emplace_back(p.x(), p.y(), p.z());
  return out;
}

ExportedCase read_case(const fs::path& dir) {
  const fs::path file = dir / "case.json";
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot be read");
  ExportedCase c;
  try {
    const nlohmann::json json = nlohmann::json::parse(in);
    c.family = json.at("family").get<std::string>();
    c.id = json.at("case").get<std::string>();
    c.expected = json.at("expected").get<std::string>();
    c.max_translation_error_m = json.at("max_translation_error_m").get<double>();
    c.max_rotation_error_deg = json.at("max_rotation_error_deg").get<double>();
    const std::vector<double> truth = json.at("T_reference_current").get<std::vector<double>>();
    if (truth.size() != 16) throw std::runtime_error(file.string() + ": T_reference_current needs 16 numbers");
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = truth[static_cast<std::size_t>(i)];
    c.truth = to_pose_checked(M, file.string() + ": T_reference_current");
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
  c.reference = read_xyz(dir / "reference.ply");
  c.current = read_xyz(dir / "current.ply");
  return c;
}

std::vector<fs::path> case_dirs(const fs::path& cases) {
  if (!fs::is_directory(cases)) throw std::runtime_error(cases.string() + ": not a directory of exported cases");
  std::vector<fs::path> dirs;
  for (const auto& entry : fs::directory_iterator(cases)) {
    if (fs::is_regular_file(entry.path() / "case.json")) dirs.push_back(entry.path());
  }
  std::sort(dirs.begin(), dirs.end());
  if (dirs.empty()) {
    throw std::runtime_error(cases.string() + ": no exported cases (run the experiment with --export-cases " +
                             cases.string() + ")");
  }
  return dirs;
}

// generalization_open3d.py's errors(): the distance between the translations [m] and the angle of truth^-1 * T [deg].
std::pair<double, double> errors(const Eigen::Isometry3d& T, const Eigen::Isometry3d& truth) {
  return {translation_distance_m(T, truth), rad_to_deg(rotation_distance_rad(T, truth))};
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char ch : text) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return quoted + "\"";
}

struct Method {
  std::string name;
  std::function<PclRegistration(const XyzCloud::ConstPtr&, const XyzCloud::ConstPtr&)> run;
};

int run(int argc, char** argv) {
  CLI::App app{"recal-generalization-pcl: PCL's multi-scale registration on the cases of `recal experiment "
               "generalization --export-cases DIR`, one thread"};
  std::string cases, csv_path, methods_list = "point-to-plane,gicp";
  app.add_option("cases", cases, "the directory given to --export-cases")->required();
  app.add_option("--csv", csv_path, "write one row per case and method here (generalization_open3d.py's schema)")
      ->required();
  app.add_option("--methods", methods_list, "comma-separated: point-to-plane, gicp")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::vector<Method> methods;
  if (methods_list.find("point-to-plane") != std::string::npos) {
    methods.push_back({"PCL point-to-plane from the identity", pcl_point_to_plane});
  }
  if (methods_list.find("gicp") != std::string::npos) methods.push_back({"PCL GICP from the identity", pcl_gicp});
  if (methods.empty()) throw std::runtime_error("--methods " + methods_list + ": none of point-to-plane, gicp");
  // PCL reports a scale that found too few correspondences on stderr; the pose it ends at is judged like any other.
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);

  const std::vector<fs::path> dirs = case_dirs(cases);
  std::ofstream csv(csv_path);
  if (!csv) throw std::runtime_error(csv_path + ": cannot be written");
  csv << "family,case,expected,method,within,fitness,translation_error_m,rotation_error_deg,ms\n"
      << std::setprecision(17);
  for (std::size_t n = 0; n < dirs.size(); ++n) {
    const ExportedCase c = read_case(dirs[n]);
    for (const Method& method : methods) {
      const CallTimer timer;
      const PclRegistration result = method.run(c.current, c.reference);
      PeerRun timing;
      timer.stop(timing);
      const auto [t, r] = errors(result.T_target_source, c.truth);
      const bool within = t <= c.max_translation_error_m && r <= c.max_rotation_error_deg;
      csv << csv_field(c.family) << ',' << csv_field(c.id) << ',' << csv_field(c.expected) << ','
          << csv_field(method.name) << ',' << (within ? "True" : "False") << ',' << result.fitness << ',' << t << ','
          << r << ',' << timing.cpu_ms << '\n';
    }
    csv.flush();
    std::cerr << '\r' << n + 1 << '/' << dirs.size() << " cases" << std::flush;
  }
  std::cerr << '\n';
  return 0;
}

}  // namespace
}  // namespace recal::peers

int main(int argc, char** argv) {
  try {
    return recal::peers::run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "recal-generalization-pcl: " << e.what() << "\n";
    return 2;
  }
}
