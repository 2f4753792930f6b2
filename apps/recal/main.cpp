// recal: markerless re-estimation of a depth + IR camera's extrinsic calibration.
#include <iostream>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "commands.hpp"

namespace {

// Memory a recalibration frees stays with the process for the next one. By default glibc hands large blocks back
// to the system, so every later frame pays a first-touch page fault again for each 4 KiB of its clouds: about 1100
// faults per recalibration, 12 us each on this project's virtual machine, 14 of a cold call's 24 ms. The process
// keeps the heap it reached at its peak instead (the monitor, experiments and demo run many frames in one process).
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);   // blocks up to 32 MiB from the heap, not from a fresh mapping each
  mallopt(M_TRIM_THRESHOLD, 512 << 20);  // and the heap is not shrunk back below 512 MiB of free space
#endif
}

}  // namespace

int main(int argc, char** argv) {
  using namespace recal::cli;
  keep_freed_memory();
  CLI::App app{"recal: re-estimates a depth + IR camera's pose in its work cell after a bump, without markers.\n"
               "Exit codes: 0 success, 1 computed but rejected (or runtime failure), 2 bad input or usage,\n"
               "3 recalibrate / monitor accepted a calibration but could not write it (--out)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "recal 0.1.0");

  const std::vector<Command> commands = {
      add_version_command(app),
      add_info_command(app),
      add_convert_command(app),
      add_calibration_command(app),
      add_simulate_command(app),
      add_register_command(app),
      add_experiment_command(app),
      add_recalibrate_command(app),
      add_monitor_command(app),
      add_demo_command(app),
      add_features_command(app),
      add_match_command(app),
      add_export_command(app),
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
