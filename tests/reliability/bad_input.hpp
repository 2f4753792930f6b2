#pragma once
// The bad-input corpus: malformed inputs fed to the CLI, one table per subcommand (bad_input_<command>.cpp).
//
// Every row writes its input into a fresh directory and names the call, the file the message must name and the
// problem it must state. bad_input_test.cpp runs each row and checks what a user (or a supervising script) relies
// on: the exit code (2 bad input, 1 a valid input whose result is rejected or a write that failed), no signal,
// nothing on stdout, exactly one "[recal] " line on stderr naming the file and the problem, and no file created,
// changed or left behind anywhere in the directory (no partial output, no staging folder, inputs untouched).
// A rejected result (result_on_stdout) is printed as the command's result instead: exit 1, stdout names the file
// and the problem, stderr stays empty, nothing is written.
//
// A new subcommand adds its table: a function returning std::vector<BadInputCase> declared below, defined in
// bad_input_<command>.cpp, and one line in all_bad_inputs() (bad_input_test.cpp).

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace recal::testing {

struct CliCall {
  std::string arguments;  ///< after "recal " (paths quoted with quoted())
  std::string file;       ///< the message must contain this (usually the full path of the bad file)
  std::string problem;    ///< and this
  int exit_code = 2;
  /// A valid input whose result is rejected (exit 1): the command prints its result (--json) on stdout, which must
  /// name `file` and state `problem`, and nothing on stderr.
  bool result_on_stdout = false;
};

struct BadInputCase {
  std::string name;  ///< test name: letters, digits and underscores
  /// Writes the input under `dir` (an empty directory) and returns the call.
  std::function<CliCall(const std::filesystem::path& dir)> prepare;
};

/// gtest prints a row by its name.
inline void PrintTo(const BadInputCase& c, std::ostream* os) { *os << c.name; }

std::vector<BadInputCase> info_bad_inputs();
std::vector<BadInputCase> convert_bad_inputs();
std::vector<BadInputCase> simulate_bad_inputs();
std::vector<BadInputCase> register_bad_inputs();
std::vector<BadInputCase> recalibrate_bad_inputs();
std::vector<BadInputCase> monitor_bad_inputs();
std::vector<BadInputCase> features_bad_inputs();
std::vector<BadInputCase> match_bad_inputs();
std::vector<BadInputCase> calibration_bad_inputs();

}  // namespace recal::testing
