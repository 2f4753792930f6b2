#pragma once
// Every subcommand of `recal`, one file each (apps/recal/<name>.cpp).

#include "cli.hpp"

namespace recal::cli {

Command add_version_command(CLI::App& parent);
Command add_info_command(CLI::App& parent);
Command add_convert_command(CLI::App& parent);
Command add_simulate_command(CLI::App& parent);
Command add_register_command(CLI::App& parent);
Command add_experiment_command(CLI::App& parent);
Command add_recalibrate_command(CLI::App& parent);
Command add_monitor_command(CLI::App& parent);
Command add_demo_command(CLI::App& parent);
Command add_features_command(CLI::App& parent);
Command add_match_command(CLI::App& parent);
/// `recal export` (apps/recal/export.cpp).
Command add_export_command(CLI::App& parent);
/// `recal calibration set` (apps/recal/calibration_set.cpp).
Command add_calibration_command(CLI::App& parent);

}  // namespace recal::cli
