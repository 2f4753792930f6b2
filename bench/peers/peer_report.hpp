#pragma once
// Results of the peer comparison: one row per (budget mode, case, method), the statistics over its repetitions, the
// true pose error and the time ratio to recal's counterpart, written as CSV and as a plain/markdown table.

#include <ostream>
#include <string>
#include <vector>

#include "peer_method.hpp"

namespace recal::peers {

struct ResultRow {
  std::string mode;  ///< "fixed" or "converged"
  std::string case_name;
  std::size_t source_points = 0, target_points = 0;
  std::string library, method, counterpart;
  bool reference = false;       ///< the recal row the counterpart's ratios divide by
  int iterations = -1;          ///< -1: not reported by the library
  int repetitions = 0;
  double cpu_ms_median = 0, cpu_ms_min = 0, wall_ms_median = 0;
  double translation_error_mm = 0, rotation_error_deg = 0;  ///< of the estimate against the ground truth
  double ratio_to_recal = 0;    ///< cpu_ms_median / the reference's (0 when there is no reference row)
  /// (cpu_ms_median / iterations) / the reference's: the ratio of the cost of one iteration, for rows whose
  /// iteration count differs from the reference's (0 when unknown).
  double ratio_per_iteration = 0;
};

/// Fills every row's ratio_to_recal from the reference row of the same mode, case and counterpart.
void fill_ratios(std::vector<ResultRow>& rows);

void write_csv(const std::string& path, const std::vector<ResultRow>& rows);
/// Reads what write_csv wrote (to print its tables again). Throws recal::Error for another format.
std::vector<ResultRow> read_csv(const std::string& path);

/// One table per (mode, case): `markdown` writes GitHub tables, otherwise aligned plain text.
void write_tables(std::ostream& out, const std::vector<ResultRow>& rows, bool markdown);

}  // namespace recal::peers
