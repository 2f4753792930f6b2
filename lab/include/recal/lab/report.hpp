#pragma once
// Small helpers for the markdown summaries the experiments write.
//
// Thread-safety: pure functions.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace recal::experiments {

/// A GitHub-flavoured markdown table (header row, separator, rows; '|' in cells escaped).
std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);

/// v with `digits` decimals ("-" for NaN).
std::string fixed_text(double v, int digits);
/// v in scientific notation with `digits` significant digits, e.g. "3.2e-05" ("-" for NaN).
std::string scientific_text(double v, int digits = 2);

/// Median of the values (NaN for none); the values are copied.
double median(std::vector<double> values);
/// The p-th percentile (p in [0, 100]) of the non-NaN values, linear between order statistics (NaN for none).
double percentile(std::vector<double> values, double p);

/// The longest run of consecutive true values: [first, last] indices (the first such run on ties), or {-1, -1}.
std::pair<int, int> longest_correct_run(const std::vector<bool>& correct);
/// Index of the last value of the run of true values that starts at index 0, or -1 when correct[0] is false.
int correct_from_start(const std::vector<bool>& correct);

/// Writes text to a file. Throws recal::Error (kRuntime) when it cannot.
void write_text_file(const std::filesystem::path& file, const std::string& text);

}  // namespace recal::experiments
