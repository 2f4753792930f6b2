#pragma once
// Simulated work cells for the CLI tests, rendered once per process and scenario (a second or two each).

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "cli_expect.hpp"
#include "support/test_data.hpp"

namespace recal::testing {

/// What `recal simulate <arguments> --out DIR` wrote (DIR/reference and DIR/current, or one recording with
/// --sequence), kept until the process ends.
inline const std::filesystem::path& simulated_cell(const std::string& arguments) {
  static std::map<std::string, std::pair<std::unique_ptr<TempDir>, std::filesystem::path>> cells;
  auto& cell = cells[arguments];
  if (!cell.first) {
    cell.first = std::make_unique<TempDir>();
    cell.second = *cell.first / "cell";
    const CliResult r = run_cli("simulate " + arguments + " --out " + quoted(cell.second));
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  return cell.second;
}

}  // namespace recal::testing
