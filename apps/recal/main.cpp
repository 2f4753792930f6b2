// recal: markerless re-estimation of a depth + IR camera's extrinsic calibration.
#include <iostream>
#include <vector>

#include "commands.hpp"

int main(int argc, char** argv) {
  using namespace recal::cli;
  CLI::App app{"recal: re-estimates a depth + IR camera's pose in its work cell after a bump, without markers.\n"
               "Exit codes: 0 success, 1 computed but rejected (or runtime failure), 2 bad input or usage."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "recal 0.1.0");

  const std::vector<Command> commands = {
      add_version_command(app),
      add_info_command(app),
      add_convert_command(app),
      add_simulate_command(app),
      add_register_command(app),
      add_experiment_command(app),
      add_recalibrate_command(app),
      add_monitor_command(app),
      add_demo_command(app),
      add_features_command(app),
      add_match_command(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 returns 0 for --help; every other parse failure is a usage error.
    const int code = app.exit(e);
    return code == 0 ? kExitSuccess : kExitBadInput;
  }
  for (const Command& command : commands) {
    if (command.app->parsed()) return run_guarded(command.run);
  }
  return kExitBadInput;
}
