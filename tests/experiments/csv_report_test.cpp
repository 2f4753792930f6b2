#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "recal/core/error.hpp"
#include "recal/lab/csv.hpp"
#include "recal/lab/report.hpp"
#include "support/test_data.hpp"

namespace recal::experiments {
namespace {

TEST(Csv, RoundTripsQuotesCommasAndLineBreaks) {
  CsvTable t;
  t.header = {"name", "value", "note"};
  t.add_row({"icp", csv_number(1.0 / 3.0), "plain"});
  t.add_row({"global+fine", csv_number(-2.5e-17), "a, b"});
  t.add_row({"x", "1", "say \"hi\"\nnext line"});
  t.add_row({"", "", ""});
  testing::TempDir dir;
  write_csv(t, dir / "t.csv");
  const CsvTable back = read_csv(dir / "t.csv");
  EXPECT_EQ(back.header, t.header);
  EXPECT_EQ(back.rows, t.rows);
  EXPECT_EQ(std::stod(back.rows[0][back.column("value")]), static_cast<double>(std::stod(csv_number(1.0 / 3.0))));
  EXPECT_NEAR(std::stod(back.rows[0][1]), 1.0 / 3.0, 1e-9);
}

TEST(Csv, NumbersKeepNineDigitsAndNameNonFinite) {
  EXPECT_EQ(csv_number(0.1f), "0.100000001");
  EXPECT_EQ(csv_number(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(csv_number(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(csv_number(1000), "1000");
}

TEST(Csv, BadTablesAreErrors) {
  EXPECT_THROW(parse_csv("a,b\n1,2,3\n"), Error);
  EXPECT_THROW(parse_csv("a,b\n\"1,2\n"), Error);
  EXPECT_THROW(parse_csv(""), Error);
  CsvTable t;
  t.header = {"a"};
  EXPECT_THROW(t.add_row({"1", "2"}), Error);
  EXPECT_THROW(t.column("b"), Error);
  EXPECT_THROW(read_csv("/nonexistent/t.csv"), Error);
  // CRLF and a missing final newline are fine.
  const CsvTable ok = parse_csv("a,b\r\n1,2\r\n3,4");
  ASSERT_EQ(ok.rows.size(), 2u);
  EXPECT_EQ(ok.rows[1][1], "4");
}

TEST(Report, MarkdownTableEscapesPipes) {
  const std::string md = markdown_table({"a", "b"}, {{"1|2", "x"}});
  EXPECT_EQ(md, "| a | b |\n|---|---|\n| 1\\|2 | x |\n");
}

TEST(Report, MedianAndNumberText) {
  EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2);
  EXPECT_DOUBLE_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_DOUBLE_EQ(median({std::nan(""), 5}), 5);
  EXPECT_EQ(fixed_text(1.26, 1), "1.3");
  EXPECT_EQ(fixed_text(std::nan(""), 1), "-");
  EXPECT_EQ(scientific_text(3.2e-5), "3.2e-05");
}

TEST(Report, CorrectRuns) {
  EXPECT_EQ(correct_from_start({true, true, false, true}), 1);
  EXPECT_EQ(correct_from_start({false, true}), -1);
  EXPECT_EQ(correct_from_start({}), -1);
  EXPECT_EQ(longest_correct_run({true, false, true, true, true, false, true}), std::make_pair(2, 4));
  EXPECT_EQ(longest_correct_run({false, false}), std::make_pair(-1, -1));
  EXPECT_EQ(longest_correct_run({true, true}), std::make_pair(0, 1));
  EXPECT_EQ(longest_correct_run({true, false, true}), std::make_pair(0, 0));
}

}  // namespace
}  // namespace recal::experiments
