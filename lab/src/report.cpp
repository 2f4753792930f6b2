#include "recal/lab/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "recal/core/error.hpp"

namespace recal::experiments {

std::string markdown_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  auto line = [](const std::vector<std::string>& cells) {
    std::string s = "|";
    for (const std::string& cell : cells) {
      std::string escaped;
      for (char c : cell) {
        if (c == '|') escaped += '\\';
        escaped += c == '\n' ? ' ' : c;
      }
      s += " " + escaped + " |";
    }
    return s + "\n";
  };
  std::string out = line(header);
  out += "|";
  for (std::size_t i = 0; i < header.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& row : rows) out += line(row);
  return out;
}

std::string fixed_text(double v, int digits) {
  if (std::isnan(v)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

std::string scientific_text(double v, int digits) {
  if (std::isnan(v)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*e", std::max(0, digits - 1), v);
  return buffer;
}

double median(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }), values.end());
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

double percentile(std::vector<double> values, double p) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return std::isnan(v); }), values.end());
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double position = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const std::size_t below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  const double f = position - static_cast<double>(below);
  return values[below] + f * (values[above] - values[below]);
}

std::pair<int, int> longest_correct_run(const std::vector<bool>& correct) {
  std::pair<int, int> best{-1, -1};
  int start = -1;
  for (int i = 0; i <= static_cast<int>(correct.size()); ++i) {
    const bool ok = i < static_cast<int>(correct.size()) && correct[static_cast<std::size_t>(i)];
    if (ok && start < 0) start = i;
    if (!ok && start >= 0) {
      if (best.first < 0 || i - 1 - start > best.second - best.first) best = {start, i - 1};
      start = -1;
    }
  }
  return best;
}

int correct_from_start(const std::vector<bool>& correct) {
  int last = -1;
  while (last + 1 < static_cast<int>(correct.size()) && correct[static_cast<std::size_t>(last + 1)]) ++last;
  return last;
}

void write_text_file(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  if (!out) throw Error(file.string(), "cannot open for writing", ErrorKind::kRuntime);
  out << text;
  out.flush();
  if (!out) throw Error(file.string(), "write failed", ErrorKind::kRuntime);
}

}  // namespace recal::experiments
