// Runs every row of the bad-input corpus (bad_input.hpp) through the recal CLI.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "bad_input.hpp"
#include "support/test_data.hpp"

namespace recal::testing {
namespace {

namespace fs = std::filesystem;

std::vector<BadInputCase> all_bad_inputs() {
  std::vector<BadInputCase> all;
  for (auto table : {info_bad_inputs, convert_bad_inputs, simulate_bad_inputs, register_bad_inputs,
                     recalibrate_bad_inputs, monitor_bad_inputs, features_bad_inputs, match_bad_inputs,
                     calibration_bad_inputs}) {
    for (BadInputCase& c : table()) all.push_back(std::move(c));
  }
  return all;
}

/// Every file and folder under `dir` with its contents, to tell whether a call created, changed or left anything.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> entries;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string relative = fs::relative(entry.path(), dir).string();
    entries[relative] = entry.is_directory() ? std::string("<dir>") : read_file(entry.path());
  }
  return entries;
}

std::string difference(const std::map<std::string, std::string>& before,
                       const std::map<std::string, std::string>& after) {
  std::string text;
  for (const auto& [name, content] : after) {
    const auto it = before.find(name);
    if (it == before.end()) text += " created " + name + ";";
    else if (it->second != content) text += " changed " + name + ";";
  }
  for (const auto& [name, content] : before) {
    if (!after.count(name)) text += " removed " + name + ";";
  }
  return text;
}

class BadInput : public ::testing::TestWithParam<BadInputCase> {};

TEST_P(BadInput, OneClearLineNoSignalNoOutputLeftBehind) {
  TempDir dir;
  const CliCall call = GetParam().prepare(dir.path());
  const auto before = snapshot(dir.path());
  const CliResult r = run_cli(call.arguments);
  SCOPED_TRACE("recal " + call.arguments);
  EXPECT_FALSE(r.signaled) << r.err;
  EXPECT_EQ(r.exit_code, call.exit_code) << r.err;
  if (call.result_on_stdout) {
    EXPECT_EQ(r.err, "");
    EXPECT_NE(r.out.find(call.file), std::string::npos) << "result does not name " << call.file << ": " << r.out;
    EXPECT_NE(r.out.find(call.problem), std::string::npos)
        << "result does not say \"" << call.problem << "\": " << r.out;
    // A run that reached a verdict had good input: the reference model it built is kept beside the calibration
    // for the next run (docs/USER_GUIDE.md, "The saved reference model"); nothing else changes.
    std::map<std::string, std::string> after = snapshot(dir.path());
    if (!before.count("reference/calibration.refmodel")) after.erase("reference/calibration.refmodel");
    EXPECT_EQ(difference(before, after), "");
    return;
  }
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("[recal] ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(call.file), std::string::npos) << "message does not name " << call.file << ": " << r.err;
  EXPECT_NE(r.err.find(call.problem), std::string::npos) << "message does not say \"" << call.problem << "\": " << r.err;
  EXPECT_EQ(difference(before, snapshot(dir.path())), "");
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadInput, ::testing::ValuesIn(all_bad_inputs()),
                         [](const ::testing::TestParamInfo<BadInputCase>& row) { return row.param.name; });

TEST(BadInputCorpus, CoversAtLeastFortyInputsWithDistinctNames) {
  const std::vector<BadInputCase> all = all_bad_inputs();
  EXPECT_GE(all.size(), 40u);
  std::vector<std::string> names;
  for (const BadInputCase& c : all) names.push_back(c.name);
  std::sort(names.begin(), names.end());
  EXPECT_EQ(std::adjacent_find(names.begin(), names.end()), names.end());
}

}  // namespace
}  // namespace recal::testing
