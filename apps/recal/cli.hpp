#pragma once
// Shared pieces of the recal command line: exit codes, the error boundary and JSON output.

#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace recal::cli {

/// Exit codes, the same for every subcommand.
enum ExitCode : int {
  kExitSuccess = 0,   ///< done, result accepted
  kExitRejected = 1,  ///< computed but rejected, or a runtime failure (write failed, ...)
  kExitBadInput = 2,  ///< bad input or usage
  /// recalibrate / monitor: a result was accepted and printed, but the calibration could not be written (--out)
  kExitWriteFailed = 3,
};

/// Runs a subcommand body; turns recal::Error and other exceptions into one line on stderr and an exit code.
int run_guarded(const std::function<int()>& body);

/// Prints a JSON value on stdout (pretty, with a trailing newline).
void print_json(const nlohmann::json& value);

/// Each subcommand registers itself on the app and sets `run` to its body; main() runs the one that was chosen.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

}  // namespace recal::cli
