#include "json_fields.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <vector>

#include "file_bytes.hpp"
#include "recal/core/error.hpp"

namespace recal::io_detail {
namespace {

std::string type_name(const nlohmann::json& json) {
  if (json.is_null()) return "null (JSON has no NaN or infinity; null often stands for one)";
  return json.type_name();
}

// Optimal string alignment distance: insertions, deletions, substitutions and swaps of neighbours, ignoring case,
// which covers the slips of typing a field name by hand ("worksapce", "T_World_camera", "depth_scale").
std::size_t typing_distance(const std::string& a, const std::string& b) {
  const auto lower = [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); };
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1])) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

}  // namespace

nlohmann::json parse_json(const std::string& text, const std::string& context) {
  // A limit on nesting: nlohmann::json parses iteratively, but copying and printing a value recurse once per level,
  // so a file of 100000 '[' would overflow the stack later. recal's files nest a few levels deep.
  const auto limit_depth = [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
    if (depth > kMaxJsonDepth) {
      throw Error(context, "JSON nested more than " + std::to_string(kMaxJsonDepth) + " levels deep");
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, limit_depth);
  } catch (const nlohmann::json::parse_error& e) {
    // nlohmann reports a byte offset; a line and column are what an editor shows.
    const std::size_t byte = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < byte; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    const std::string where = text.empty() ? "empty file" : "line " + std::to_string(line) + ", column " +
                                                                std::to_string(column);
    throw Error(context, "not valid JSON (" + where + "; NaN, Infinity, comments and trailing commas are not JSON)");
  } catch (const nlohmann::json::exception& e) {
    // A number beyond the range of a double (1e400) is valid JSON syntax that nlohmann rejects as out_of_range.
    const std::string what = e.what();
    const std::size_t prefix = what.find("] ");
    throw Error(context, "unreadable JSON value (" + (prefix == std::string::npos ? what : what.substr(prefix + 2)) +
                             ")");
  }
}

nlohmann::json read_json_file(const std::filesystem::path& file) { return parse_json(read_file_bytes(file), file.string()); }

void require_object(const nlohmann::json& json, const std::string& field, const std::string& context) {
  if (!json.is_object()) throw Error(context, field + " must be an object, got " + type_name(json));
}

const nlohmann::json& require_field(const nlohmann::json& object, const char* key, const std::string& field,
                                    const std::string& context) {
  const auto it = object.find(key);
  if (it == object.end()) throw Error(context, "missing field " + field);
  return *it;
}

double finite_number(const nlohmann::json& json, const std::string& field, const std::string& context) {
  if (!json.is_number()) throw Error(context, field + " must be a number, got " + type_name(json));
  const double value = json.get<double>();
  if (!std::isfinite(value)) throw Error(context, field + " must be finite");
  return value;
}

long long integer(const nlohmann::json& json, const std::string& field, const std::string& context, long long min,
                  long long max) {
  if (!json.is_number_integer()) {
    if (json.is_number_float()) {
      const double value = json.get<double>();
      if (std::isfinite(value) && value == std::floor(value) && std::abs(value) < 9e15) {
        const auto rounded = static_cast<long long>(value);
        if (rounded >= min && rounded <= max) return rounded;
      }
    }
    throw Error(context, field + " must be an integer, got " + type_name(json));
  }
  if (json.is_number_unsigned() && json.get<unsigned long long>() > static_cast<unsigned long long>(max)) {
    throw Error(context, field + " must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                             std::to_string(json.get<unsigned long long>()));
  }
  const long long value = json.get<long long>();
  if (value < min || value > max) {
    throw Error(context, field + " must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                             std::to_string(value));
  }
  return value;
}

std::string string_value(const nlohmann::json& json, const std::string& field, const std::string& context) {
  if (!json.is_string()) throw Error(context, field + " must be a string, got " + type_name(json));
  return json.get<std::string>();
}

void refuse_unknown_fields(const nlohmann::json& object, std::initializer_list<const char*> known,
                           const std::string& prefix, const std::string& context) {
  for (const auto& item : object.items()) {
    // Not a structured binding: C++17 lambdas cannot capture those (clang rejects it).
    const std::string& key = item.key();
    if (std::any_of(known.begin(), known.end(), [&](const char* k) { return key == k; })) continue;
    // A suggestion only when the slip is small against the name's length: "colour_camera" is no "camera".
    const char* nearest = nullptr;
    std::size_t best = std::max<std::size_t>(2, key.size() / 3) + 1;
    for (const char* k : known) {
      const std::size_t distance = typing_distance(key, k);
      if (distance < best) {
        best = distance;
        nearest = k;
      }
    }
    std::string names;
    for (const char* k : known) names += (names.empty() ? "" : ", ") + prefix + k;
    throw Error(context, "unknown field " + prefix + key +
                             (nearest ? " (did you mean " + prefix + nearest + "?)" : " (known fields: " + names + ")"));
  }
}

namespace {

// Numbers (a matrix row, a box corner) read best on one line; strings (notes) one per line.
bool all_scalars(const nlohmann::json& array) {
  return std::all_of(array.begin(), array.end(), [](const nlohmann::json& e) {
    return e.is_number() || e.is_boolean() || e.is_null();
  });
}

void pretty(const nlohmann::json& j, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent) + 2, ' ');
  const std::string close(static_cast<std::size_t>(indent), ' ');
  if (j.is_object()) {
    if (j.empty()) {
      out += "{}";
      return;
    }
    out += "{\n";
    bool first = true;
    auto member = [&](const std::string& key, const nlohmann::json& value) {
      if (!first) out += ",\n";
      first = false;
      out += pad + nlohmann::json(key).dump() + ": ";
      pretty(value, indent + 2, out);
    };
    // "format" first, so that a reader sees what the file is before anything else; the rest sorted.
    if (const auto format = j.find("format"); format != j.end()) member("format", *format);
    for (const auto& [key, value] : j.items()) {
      if (key != "format") member(key, value);
    }
    out += "\n" + close + "}";
  } else if (j.is_array() && !j.empty() && !all_scalars(j)) {
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (i) out += ",\n";
      out += pad;
      pretty(j[i], indent + 2, out);
    }
    out += "\n" + close + "]";
  } else if (j.is_array()) {
    out += "[";
    for (std::size_t i = 0; i < j.size(); ++i) out += (i ? ", " : "") + j[i].dump();
    out += "]";
  } else {
    out += j.dump();
  }
}

}  // namespace

std::string pretty_json(const nlohmann::json& json) {
  std::string out;
  pretty(json, 0, out);
  return out + "\n";
}

}  // namespace recal::io_detail
