#include "recal/lab/experiment.hpp"

#include <system_error>

#include "recal/core/error.hpp"
#include "recal/lab/bunny_sweep.hpp"
#include "recal/lab/generalization.hpp"
#include "recal/lab/keypoints.hpp"
#include "recal/lab/monitor_soak.hpp"
#include "recal/lab/real_data.hpp"
#include "recal/lab/select_detector.hpp"
#include "recal/lab/suite.hpp"
#include "recal/lab/workcell.hpp"

namespace recal::experiments {

const std::vector<ExperimentDefinition>& experiment_list() {
  static const std::vector<ExperimentDefinition> list = {
      {"bunny-sweep",
       "the study's Table 2 (figures 35-41): ICP, NICP, GICP, NDT and global+fine on the bunny moved 0-4 m and "
       "0-90 deg; MSE and true pose error",
       &run_bunny_sweep},
      {"workcell",
       "the study's Tables 3-6: the simulated empty table pushed by hand, full / no people / no floor / table only; "
       "ICP, GICP, NICP, NDT and recal's pipeline: MSE, true error, time",
       &run_workcell},
      {"keypoints",
       "the study's Tables 7-10: the simulated filled bench, sensor moved; every detector with the study's keypoint "
       "ICP and recal's matches + RANSAC: MSE, true error, time, keypoints; keypoint vs dense time",
       &run_keypoints},
      {"suite",
       "500 seeded simulated scenarios (bumps, bench shifts, people, noise, large motions) through the "
       "Recalibrator: success, accepted-and-wrong, rejections by reason, error and time percentiles",
       &run_suite},
      {"generalization",
       "the verdict on data the built-in scenes did not make, per family: real frames re-seen from bumped cameras, "
       "procedural, unmoved, degenerate and rearranged cells, real pairs with their truth; with and without IR",
       &run_generalization},
      {"real", "real scans with ground truth (bunny bun0 -> bun4): pose error of every method and of global+fine",
       &run_real},
      {"select-detector",
       "rank the keypoint detectors on perturbations of a cell's reference (--reference DIR, else the simulated "
       "filled bench) and write the winner into calibration.json",
       &run_select_detector},
      {"monitor",
       "the bump monitor on simulated streams: false alarms over 10,000 frames with people moving, 2 mm / 0.1 deg "
       "bumps confirmed within 3 frames, time per frame",
       &run_monitor_soak},
  };
  return list;
}

const ExperimentDefinition* find_experiment(const std::string& name) {
  for (const ExperimentDefinition& e : experiment_list()) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

std::string experiment_names() {
  std::string names;
  for (const ExperimentDefinition& e : experiment_list()) names += (names.empty() ? "" : ", ") + e.name;
  return names;
}

ExperimentOutput run_experiment(const std::string& name, const ExperimentOptions& options) {
  const ExperimentDefinition* experiment = find_experiment(name);
  if (!experiment) {
    throw Error("unknown experiment '" + name + "' (known: " + experiment_names() + ")", ErrorKind::kUsage);
  }
  if (options.num_threads < 1) throw Error("experiment: num_threads must be at least 1", ErrorKind::kUsage);
  if (options.out_dir.empty()) throw Error("experiment: no output directory given", ErrorKind::kUsage);
  const std::filesystem::path directory = options.out_dir / name;
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory)) {
    throw Error(directory.string(), "cannot create the output directory: " + ec.message(), ErrorKind::kRuntime);
  }
  return experiment->run(options, directory);
}

}  // namespace recal::experiments
