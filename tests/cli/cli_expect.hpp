#pragma once
// What the CLI tests expect of every rejected input.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "support/test_data.hpp"

namespace recal::testing {

/// A path quoted for the shell that run_cli uses.
inline std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

/// Bad input: exit 2, no crash, nothing on stdout, one line on stderr that names the file and the problem.
inline void expect_bad_input(const CliResult& r, const std::string& file, const std::string& problem) {
  EXPECT_FALSE(r.signaled);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("[recal] ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(problem), std::string::npos) << r.err;
}

}  // namespace recal::testing
