#include "peer_report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "recal/core/error.hpp"

namespace recal::peers {
namespace {

std::string fixed_digits(double value, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << value;
  return s.str();
}

// Three significant digits at most, never scientific: 0.0123, 1.23, 12.3, 1234.
std::string significant(double value) {
  const double magnitude = std::abs(value);
  if (magnitude >= 100) return fixed_digits(value, 0);
  if (magnitude >= 10) return fixed_digits(value, 1);
  if (magnitude >= 1) return fixed_digits(value, 2);
  if (magnitude >= 0.1) return fixed_digits(value, 3);
  return fixed_digits(value, 4);
}

std::vector<std::string> cells(const ResultRow& row) {
  const bool has_iterations = row.iterations > 0;
  return {row.library,
          row.method,
          has_iterations ? std::to_string(row.iterations) : "-",
          significant(row.cpu_ms_median),
          has_iterations ? significant(row.cpu_ms_median / row.iterations) : "-",
          significant(row.translation_error_mm),
          significant(row.rotation_error_deg),
          row.ratio_to_recal > 0 ? fixed_digits(row.ratio_to_recal, 2) + (row.reference ? " (ref)" : "") : "-",
          row.ratio_per_iteration > 0 ? fixed_digits(row.ratio_per_iteration, 2) : "-"};
}

const std::vector<std::string> kHeader = {"library", "method", "iterations", "CPU ms (median)", "ms / iteration",
                                          "t err mm", "R err deg", "time / recal",
                                          "per iteration / recal"};

void write_table(std::ostream& out, const std::vector<const ResultRow*>& rows, bool markdown) {
  std::vector<std::vector<std::string>> table{kHeader};
  for (const ResultRow* row : rows) table.push_back(cells(*row));
  if (markdown) {
    for (std::size_t r = 0; r < table.size(); ++r) {
      out << '|';
      for (const std::string& cell : table[r]) out << ' ' << cell << " |";
      out << '\n';
      if (r == 0) {
        out << '|';
        for (std::size_t c = 0; c < table[r].size(); ++c) out << (c < 2 ? "---|" : "--:|");
        out << '\n';
      }
    }
    return;
  }
  std::vector<std::size_t> width(kHeader.size(), 0);
  for (const auto& line : table) {
    for (std::size_t c = 0; c < line.size(); ++c) width[c] = std::max(width[c], line[c].size());
  }
  for (const auto& line : table) {
    for (std::size_t c = 0; c < line.size(); ++c) {
      out << (c < 2 ? std::left : std::right) << std::setw(static_cast<int>(width[c])) << line[c] << "  ";
    }
    out << '\n';
  }
}

}  // namespace

void fill_ratios(std::vector<ResultRow>& rows) {
  for (ResultRow& row : rows) {
    row.ratio_to_recal = 0;
    row.ratio_per_iteration = 0;
    for (const ResultRow& other : rows) {
      if (other.reference && other.mode == row.mode && other.case_name == row.case_name &&
          other.counterpart == row.counterpart && other.cpu_ms_median > 0) {
        row.ratio_to_recal = row.cpu_ms_median / other.cpu_ms_median;
        if (row.iterations > 0 && other.iterations > 0) {
          row.ratio_per_iteration = row.ratio_to_recal * other.iterations / row.iterations;
        }
      }
    }
  }
}

void write_csv(const std::string& path, const std::vector<ResultRow>& rows) {
  std::ofstream out(path);
  if (!out) throw Error(path, "cannot open for writing", ErrorKind::kRuntime);
  out << "mode,case,source_points,target_points,library,method,counterpart,reference,iterations,repetitions,"
         "cpu_ms_median,cpu_ms_min,wall_ms_median,translation_error_mm,rotation_error_deg,ratio_to_recal,"
         "ratio_per_iteration\n";
  out << std::setprecision(9);
  for (const ResultRow& r : rows) {
    out << r.mode << ',' << r.case_name << ',' << r.source_points << ',' << r.target_points << ',' << r.library
        << ",\"" << r.method << "\"," << r.counterpart << ',' << (r.reference ? 1 : 0) << ',' << r.iterations << ','
        << r.repetitions << ',' << r.cpu_ms_median << ',' << r.cpu_ms_min << ',' << r.wall_ms_median << ','
        << r.translation_error_mm << ',' << r.rotation_error_deg << ',' << r.ratio_to_recal << ','
        << r.ratio_per_iteration << '\n';
  }
  if (!out) throw Error(path, "write failed", ErrorKind::kRuntime);
}

std::vector<ResultRow> read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path, "cannot open");
  std::string line;
  std::getline(in, line);
  if (line.rfind("mode,case,source_points", 0) != 0) throw Error(path, "not a recal-peers CSV");
  std::vector<ResultRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    // Fields are plain except the method name, which is quoted and may hold commas.
    std::vector<std::string> f;
    for (std::size_t i = 0; i <= line.size();) {
      std::size_t end;
      if (i < line.size() && line[i] == '"') {
        end = line.find('"', i + 1);
        if (end == std::string::npos) throw Error(path, "unterminated quote: " + line);
        f.push_back(line.substr(i + 1, end - i - 1));
        end = end + 1;
      } else {
        end = std::min(line.find(',', i), line.size());
        f.push_back(line.substr(i, end - i));
      }
      i = end + 1;
    }
    if (f.size() < 16) throw Error(path, "too few fields: " + line);
    ResultRow r;
    r.mode = f[0];
    r.case_name = f[1];
    r.source_points = std::stoul(f[2]);
    r.target_points = std::stoul(f[3]);
    r.library = f[4];
    r.method = f[5];
    r.counterpart = f[6];
    r.reference = f[7] == "1";
    r.iterations = std::stoi(f[8]);
    r.repetitions = std::stoi(f[9]);
    r.cpu_ms_median = std::stod(f[10]);
    r.cpu_ms_min = std::stod(f[11]);
    r.wall_ms_median = std::stod(f[12]);
    r.translation_error_mm = std::stod(f[13]);
    r.rotation_error_deg = std::stod(f[14]);
    rows.push_back(r);
  }
  fill_ratios(rows);
  return rows;
}

void write_tables(std::ostream& out, const std::vector<ResultRow>& rows, bool markdown) {
  std::vector<std::pair<std::string, std::string>> groups;
  for (const ResultRow& row : rows) {
    const std::pair<std::string, std::string> key(row.mode, row.case_name);
    if (std::find(groups.begin(), groups.end(), key) == groups.end()) groups.push_back(key);
  }
  for (const auto& [mode, case_name] : groups) {
    std::vector<const ResultRow*> group;
    for (const ResultRow& row : rows) {
      if (row.mode == mode && row.case_name == case_name) group.push_back(&row);
    }
    const ResultRow& first = *group.front();
    out << (markdown ? "#### " : "== ") << case_name << ", " << mode << " budget (" << first.source_points
        << " -> " << first.target_points << " points, " << first.repetitions << " repetitions)\n";
    if (markdown) out << '\n';
    write_table(out, group, markdown);
    out << '\n';
  }
}

}  // namespace recal::peers
