#pragma once
// Comma-separated tables for experiment results (RFC 4180: fields with a comma, quote or line break are quoted,
// quotes doubled). Numbers are written with 9 significant digits, enough to read a float back exactly.
//
// Thread-safety: plain values and pure functions.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace recal::experiments {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  ///< each as long as header

  /// Index of the column named `name`; throws recal::Error (kUsage) when there is none.
  std::size_t column(const std::string& name) const;
  /// Appends a row; throws recal::Error (kUsage) unless it has one field per column.
  void add_row(std::vector<std::string> row);
};

/// A number as a CSV field: %.9g, and "nan", "inf", "-inf" for the non-finite.
std::string csv_number(double value);

/// Writes the table. Throws recal::Error (kRuntime) when the file cannot be written.
void write_csv(const CsvTable& table, const std::filesystem::path& file);
/// Parses text written by write_csv (or any RFC 4180 table with a header line). Throws recal::Error (kBadInput)
/// naming `context` and the line for unbalanced quotes or a row whose field count differs from the header's.
CsvTable parse_csv(const std::string& text, const std::string& context = "csv");
/// Reads and parses a file. Throws recal::Error naming the file.
CsvTable read_csv(const std::filesystem::path& file);

}  // namespace recal::experiments
