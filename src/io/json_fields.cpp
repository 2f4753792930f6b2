#include "json_fields.hpp"

#include <algorithm>
#include <cmath>

#include "file_bytes.hpp"
#include "recal/core/error.hpp"

namespace recal::io_detail {
namespace {

std::string type_name(const nlohmann::json& json) {
  if (json.is_null()) return "null (JSON has no NaN or infinity; null often stands for one)";
  return json.type_name();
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
