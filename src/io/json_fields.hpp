#pragma once
// Typed, validated access to JSON fields for the io readers (internal to recal_io). Every error names the file
// (`context`) and the field path ("camera.fx").

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace recal::io_detail {

/// Deepest nesting of arrays and objects the readers accept.
constexpr int kMaxJsonDepth = 64;

/// Parses JSON text; a syntax error names `context` (the file), line and column; a number out of the range of a
/// double or nesting deeper than kMaxJsonDepth is an error too. Throws recal::Error only.
nlohmann::json parse_json(const std::string& text, const std::string& context);
/// parse_json of a whole file.
nlohmann::json read_json_file(const std::filesystem::path& file);

/// json[key] of an object; throws "missing field <field>" when absent. `field` is the full path for messages.
const nlohmann::json& require_field(const nlohmann::json& object, const char* key, const std::string& field,
                                    const std::string& context);
/// Throws unless `json` is an object.
void require_object(const nlohmann::json& json, const std::string& field, const std::string& context);
/// A finite number (integers accepted; booleans, strings and null are not).
double finite_number(const nlohmann::json& json, const std::string& field, const std::string& context);
/// An integer in [min, max].
long long integer(const nlohmann::json& json, const std::string& field, const std::string& context,
                  long long min, long long max);
/// Indented JSON with arrays of scalars on one line (a 4x4 pose reads as four rows); numbers are printed exactly
/// as nlohmann::json prints them (shortest text that reads back bit for bit). Ends with a newline.
std::string pretty_json(const nlohmann::json& json);

std::string string_value(const nlohmann::json& json, const std::string& field, const std::string& context);

/// Throws for the first member of `object` whose key is not in `known`, naming it with `prefix` (its path) and the
/// nearest known key when one is a typing slip away: "unknown field worksapce_world (did you mean
/// workspace_world?)". A field recal does not read is refused rather than ignored, because a misspelt optional
/// field (the workspace, the sensor range) would otherwise change what recal does without a word.
void refuse_unknown_fields(const nlohmann::json& object, std::initializer_list<const char*> known,
                           const std::string& prefix, const std::string& context);

}  // namespace recal::io_detail
