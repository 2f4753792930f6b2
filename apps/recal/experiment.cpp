// recal experiment NAME --out DIR: runs one of the study's experiments (or recal's own) and writes CSV, PNG plots and
// summary.md into DIR/NAME/, with a progress bar on a terminal.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <opencv2/core/utility.hpp>

#include "commands.hpp"
#include "recal/core/error.hpp"
#include "recal/lab/experiment.hpp"

namespace recal::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct ExperimentCliOptions {
  std::string name;
  std::string out;
  std::string data;
  std::string reference;
  bool quick = false;
  int threads = 1;
  std::uint64_t seed = 1;
  std::string detector;
  std::string export_cases;
};

std::string duration_text(double seconds) {
  char buffer[32];
  if (seconds < 60) {
    std::snprintf(buffer, sizeof buffer, "%.0fs", seconds);
  } else {
    std::snprintf(buffer, sizeof buffer, "%dm%02ds", static_cast<int>(seconds) / 60, static_cast<int>(seconds) % 60);
  }
  return buffer;
}

// A bar redrawn in place on a terminal (at most 10 times a second), or one plain line per stage otherwise.
class ProgressPrinter {
 public:
  ProgressPrinter() : tty_(isatty(fileno(stderr)) != 0), start_(Clock::now()) {}

  void operator()(const experiments::ProgressUpdate& u) {
    const auto now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    if (!tty_) {
      if (u.stage_started) {
        ++stage_;
        std::cerr << u.experiment << ": [" << stage_ << "] " << u.stage << " (" << u.done << "/" << u.total
                  << " cases done, " << duration_text(elapsed) << ")\n";
      }
      return;
    }
    const bool last = u.done == u.total;
    if (!last && !u.stage_started && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    constexpr int kWidth = 30;
    const double fraction = u.total ? static_cast<double>(u.done) / static_cast<double>(u.total) : 1.0;
    const int filled = static_cast<int>(fraction * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar += std::string(static_cast<std::size_t>(kWidth - filled), '.');
    std::string eta;
    if (u.done > 0 && !last) eta = ", ETA " + duration_text(elapsed / fraction - elapsed);
    std::string stage = u.stage.size() > 40 ? u.stage.substr(0, 37) + "..." : u.stage;
    char line[256];
    std::snprintf(line, sizeof line, "\r%s [%s] %3.0f%% %zu/%zu %s%s \033[K", u.experiment.c_str(), bar.c_str(),
                  100 * fraction, u.done, u.total, stage.c_str(), eta.c_str());
    std::cerr << line << std::flush;
  }

  void finish(const std::string& name, std::size_t cases) {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    if (tty_) std::cerr << "\r\033[K";
    std::cerr << name << ": " << cases << " registrations in " << duration_text(elapsed) << '\n';
  }

 private:
  bool tty_;
  Clock::time_point start_;
  Clock::time_point last_draw_{};
  int stage_ = 0;
};

fs::path default_data_dir() {
  if (const char* env = std::getenv("RECAL_SHARED_DATA"); env && *env) return env;
  return "../shared/data";
}

int run_experiment_command(const ExperimentCliOptions& o) {
  std::vector<std::string> names;
  if (o.name == "all") {
    for (const auto& e : experiments::experiment_list()) names.push_back(e.name);
  } else {
    if (!experiments::find_experiment(o.name)) {
      throw Error("unknown experiment '" + o.name + "'; known: " + experiments::experiment_names() + ", all",
                  ErrorKind::kUsage);
    }
    names.push_back(o.name);
  }
  cv::setNumThreads(1);  // each case on one thread, OpenCV's calls included; --threads runs cases side by side
  for (const std::string& name : names) {
    auto printer = std::make_shared<ProgressPrinter>();
    experiments::ExperimentOptions options;
    options.out_dir = o.out;
    options.data_dir = o.data.empty() ? default_data_dir() : fs::path(o.data);
    options.reference = o.reference;
    options.quick = o.quick;
    options.num_threads = o.threads;
    options.seed = o.seed;
    options.detector = o.detector;
    options.export_cases = o.export_cases;
    options.progress = [printer](const experiments::ProgressUpdate& u) { (*printer)(u); };
    const experiments::ExperimentOutput out = experiments::run_experiment(name, options);
    printer->finish(name, out.cases);
    for (const fs::path& file : out.files) std::cout << file.string() << '\n';
  }
  return kExitSuccess;
}

}  // namespace

Command add_experiment_command(CLI::App& parent) {
  auto options = std::make_shared<ExperimentCliOptions>();
  std::string list;
  for (const auto& e : experiments::experiment_list()) list += "\n  " + e.name + ": " + e.description;
  Command command;
  command.app = parent.add_subcommand(
      "experiment", "Run one of the study's experiments and write CSV, PNG plots and summary.md into OUT/NAME/; the "
                    "files written are listed on stdout, progress goes to stderr.\nExperiments:" +
                        list + "\n  all: every experiment above");
  command.app->add_option("name", options->name, "Experiment to run (see the list above)")->required();
  command.app->add_option("--out", options->out, "Output directory (NAME/ is created in it)")->required();
  command.app->add_option("--data", options->data,
                          "Shared datasets directory (default: $RECAL_SHARED_DATA, else ../shared/data)");
  command.app->add_option("--reference", options->reference,
                          "select-detector: the work cell's reference recording (default: the simulated filled "
                          "bench)");
  command.app->add_flag("--quick", options->quick, "Reduced grid (seconds instead of minutes), for tests");
  command.app->add_option("--threads", options->threads, "Cases run concurrently (each registration on one thread)")
      ->check(CLI::Range(1, 256));
  command.app->add_option("--seed", options->seed, "Seed of every random choice (RANSAC)");
  command.app->add_option("--detector", options->detector,
                          "suite: the recalibration's first keypoint detector, e.g. 'orb' or 'akaze:max=800' (default: fast+brief; "
                          "ORB stays the fallback)");
  command.app->add_option("--export-cases", options->export_cases,
                          "generalization: also write each case's clouds (binary PLY, camera frame, every second "
                          "pixel) and its truth (case.json) into DIR/NNN/, for the peers "
                          "(bench/peers/generalization_open3d.py)");
  command.run = [options] { return run_experiment_command(*options); };
  return command;
}

}  // namespace recal::cli
