#pragma once
// Checks the experiment tests share on what an experiment wrote: finite numbers in CSV columns, readable PNGs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "recal/lab/csv.hpp"

namespace recal::experiments::testing_checks {

// Every field of these columns parses as a number and is finite.
inline void expect_finite_columns(const CsvTable& table, const std::vector<std::string>& columns) {
  for (const std::string& name : columns) {
    const std::size_t c = table.column(name);
    for (const auto& row : table.rows) {
      std::size_t used = 0;
      const double v = std::stod(row[c], &used);
      ASSERT_EQ(used, row[c].size()) << name << " = '" << row[c] << "'";
      ASSERT_TRUE(std::isfinite(v)) << name << " = " << row[c];
    }
  }
}

// A readable PNG `width` pixels wide and taller than `min_rows`.
inline void expect_png(const std::filesystem::path& file, int width, int min_rows = 300) {
  ASSERT_TRUE(std::filesystem::is_regular_file(file)) << file;
  const cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << file << " is not a readable PNG";
  EXPECT_EQ(img.cols, width) << file;
  EXPECT_GT(img.rows, min_rows) << file;
}

}  // namespace recal::experiments::testing_checks
