#pragma once
// `recal experiment NAME`: the source study's experiments (and recal's own) as reproducible runs that write a CSV of
// every case, PNG plots and a markdown summary (summary.md) into <out_dir>/<NAME>/.
//
// Each experiment is one function in its own file (src/experiments/<name>.cpp), listed once in experiment_list().
// An experiment reads its inputs from data_dir (the shared real datasets), is deterministic for a seed and a
// thread count of 1 and, for any thread count, in everything but timings: cases run in parallel, each on one
// thread, and their results are stored by case index. `quick` runs a reduced grid meant for tests.
//
// The library never prints: progress goes to the optional callback. Thread-safety: run_experiment may be called
// concurrently for different output directories.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace recal::experiments {

struct ProgressUpdate {
  std::string experiment;
  std::string stage;       ///< what runs now, e.g. "test 2: translation x+y"
  std::size_t done = 0;    ///< cases finished over the whole experiment
  std::size_t total = 0;   ///< cases in the whole experiment
  bool stage_started = false;  ///< true on the first update of a stage (its done = the cases before it)
};

/// Called after each case and at the start of each stage, from one thread at a time (never concurrently).
using ProgressCallback = std::function<void(const ProgressUpdate&)>;

struct ExperimentOptions {
  std::filesystem::path out_dir;   ///< results go to out_dir / name (created when missing)
  std::filesystem::path data_dir;  ///< root of the shared datasets (pcl_bunny/, tum_fr1_xyz_dvo_pairs/, ...)
  bool quick = false;              ///< reduced grid (for tests)
  int num_threads = 1;             ///< cases run concurrently; each registration runs on one thread
  std::uint64_t seed = 1;          ///< every random choice (RANSAC, noise) derives from it
  ProgressCallback progress;       ///< may be empty
  /// select-detector: the work cell's reference recording; empty: the simulator's filled bench.
  std::filesystem::path reference;
  /// suite: the recalibration's keypoint detector spec (feature_config.hpp), e.g. "fast+brief"; empty: the default.
  std::string detector;
  /// generalization: also write every case's clouds and truth here, for the peers (bench/peers/generalization_open3d.py);
  /// empty: none written.
  std::filesystem::path export_cases;
};

struct ExperimentOutput {
  std::filesystem::path directory;           ///< out_dir / name
  std::filesystem::path summary;             ///< directory / "summary.md"
  std::vector<std::filesystem::path> files;  ///< every file written (CSV, PNG, summary), in the order written
  std::size_t cases = 0;                     ///< registrations run
};

struct ExperimentDefinition {
  std::string name;         ///< as typed on the command line, e.g. "bunny-sweep"
  std::string description;  ///< one line for --help and the list
  ExperimentOutput (*run)(const ExperimentOptions& options, const std::filesystem::path& directory);
};

/// Every experiment recal can run, in the order of the study.
const std::vector<ExperimentDefinition>& experiment_list();
/// The experiment called `name`, or nullptr.
const ExperimentDefinition* find_experiment(const std::string& name);
/// "bunny-sweep, real" (for messages).
std::string experiment_names();

/// Runs one experiment. Throws recal::Error (kUsage) for an unknown name or num_threads < 1, (kBadInput) when a
/// dataset it needs is missing or unreadable, (kRuntime) when an output cannot be written.
ExperimentOutput run_experiment(const std::string& name, const ExperimentOptions& options);

}  // namespace recal::experiments
