// recal simulate: renders a simulated Kinect v2 work cell for a scenario and writes reference and current
// recordings with ground truth.
#include <chrono>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "recal/core/error.hpp"
#include "recal/sim/builtin_scenes.hpp"
#include "recal/sim/scenario_writer.hpp"

namespace recal::cli {
namespace {

struct SimulateOptions {
  std::string scene;
  std::string scenario;
  std::string variant;
  std::uint64_t seed = 1;
  std::uint64_t scene_seed = 0;
  int frames = 1;
  bool sequence = false;
  int threads = 1;
  std::string out;
  bool list = false;
  std::string print_scene;
};

int run_simulate(const SimulateOptions& o) {
  if (o.list) {
    std::cout << "scenes (or a scene JSON file):\n";
    for (const std::string& name : recal::sim::builtin_scene_names()) std::cout << "  " << name << "\n";
    std::cout << "scenarios:\n" << recal::sim::scenario_help();
    return kExitSuccess;
  }
  if (!o.print_scene.empty()) {
    print_json(recal::sim::builtin_scene_json(o.print_scene, o.scene_seed));
    return kExitSuccess;
  }
  if (o.scenario.empty()) throw Error("simulate: --scenario is required (see --list)", ErrorKind::kUsage);
  if (o.out.empty()) throw Error("simulate: --out DIR is required", ErrorKind::kUsage);
  if (o.frames < 1 || o.frames > 10000) throw Error("simulate: --frames must be in [1, 10000]", ErrorKind::kUsage);
  if (o.threads < 0) throw Error("simulate: --threads must be >= 0", ErrorKind::kUsage);

  recal::sim::ScenarioSpec spec = recal::sim::scenario_spec(o.scenario, o.variant, o.seed);
  spec.frames = o.frames;
  const std::string scene_name = o.scene.empty() ? spec.scene : o.scene;
  const recal::sim::Scene scene = recal::sim::load_scene(scene_name, o.scene_seed);
  recal::sim::SimulationOptions options;
  options.num_threads = o.threads;
  const auto start = std::chrono::steady_clock::now();
  const recal::sim::ScenarioResult result = recal::sim::run_scenario(scene, spec, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (o.sequence) {
    recal::sim::write_sequence(result, o.out);
  } else {
    recal::sim::write_scenario(result, o.out);
  }
  nlohmann::json summary = result.settings;
  summary["out"] = o.out;
  summary["layout"] = o.sequence ? "sequence" : "reference+current";
  summary["frames_written"] = 2 * o.frames;
  summary["render_seconds"] = seconds;
  print_json(summary);
  return kExitSuccess;
}

}  // namespace

Command add_simulate_command(CLI::App& parent) {
  auto options = std::make_shared<SimulateOptions>();
  Command command;
  CLI::App* app = parent.add_subcommand(
      "simulate",
      "Render a simulated Kinect v2 work cell for a scenario: DIR/reference and DIR/current recordings (format v1)\n"
      "with ground_truth.json (true T_world_camera per frame, bench pose, people masks) and DIR/scenario.json.");
  app->add_option("--scene", options->scene,
                  "built-in cell (empty-table, filled-bench, cluttered-bench) or a scene JSON file; default: the "
                  "scenario's own cell");
  app->add_option("--scenario", options->scenario, "scenario name (see --list)");
  app->add_option("--variant", options->variant, "scenario variant, e.g. 10 for keypoints-x, tx=0.05,rz_deg=3 for "
                                                 "camera-bump (see --list)");
  app->add_option("--seed", options->seed, "seed of noise, people's motion and random motions (default 1)");
  app->add_option("--scene-seed", options->scene_seed,
                  "seed of a built-in cell's layout variation (default 0: the canonical layout)");
  app->add_option("--frames", options->frames, "frames per recording (default 1)");
  app->add_flag("--sequence", options->sequence,
                "write one recording DIR: the reference frames, then the current frames");
  app->add_option("--threads", options->threads, "render threads, 0 = all (results do not depend on it)");
  app->add_option("--out", options->out, "output directory");
  app->add_flag("--list", options->list, "list the built-in cells and the scenarios with their variants");
  app->add_option("--print-scene", options->print_scene, "print a built-in cell's scene JSON (a template)");
  command.app = app;
  command.run = [options] { return run_simulate(*options); };
  return command;
}

}  // namespace recal::cli
