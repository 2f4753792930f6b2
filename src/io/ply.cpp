// PLY, the Stanford polygon format (Greg Turk, "The PLY Polygon File Format"): a text header of elements and their
// properties ("element vertex N", "property float x", "property list uchar int vertex_indices"), "end_header", then
// the elements in header order, as text (one element per line) or packed binary. recal reads the vertex element and
// reads past every other element and property.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

#include "cloud_finish.hpp"
#include "recal/core/error.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "scalar_codec.hpp"

namespace recal {
namespace {

using namespace io_detail;

struct PlyProperty {
  std::string name;
  Scalar type = Scalar::kFloat32;
  bool is_list = false;
  Scalar count_type = Scalar::kUint8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class Encoding { kAscii, kLittle, kBig };

struct PlyHeader {
  Encoding encoding = Encoding::kAscii;
  std::string encoding_name;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;
};

std::optional<Scalar> scalar_named(std::string_view name) {
  if (name == "char" || name == "int8") return Scalar::kInt8;
  if (name == "uchar" || name == "uint8") return Scalar::kUint8;
  if (name == "short" || name == "int16") return Scalar::kInt16;
  if (name == "ushort" || name == "uint16") return Scalar::kUint16;
  if (name == "int" || name == "int32") return Scalar::kInt32;
  if (name == "uint" || name == "uint32") return Scalar::kUint32;
  if (name == "float" || name == "float32") return Scalar::kFloat32;
  if (name == "double" || name == "float64") return Scalar::kFloat64;
  return std::nullopt;
}

PlyHeader parse_header(std::string_view bytes, const std::string& context) {
  PlyHeader h;
  std::size_t position = 0;
  std::vector<std::string_view> tokens;
  int line_number = 0;
  bool format_seen = false;
  for (;;) {
    if (position >= bytes.size()) {
      throw Error(context, line_number == 0 ? "empty file, expected a PLY point cloud"
                                            : "PLY header has no end_header line (truncated header?)");
    }
    std::size_t end = bytes.find('\n', position);
    if (end == std::string_view::npos) end = bytes.size();
    const std::string_view line = bytes.substr(position, end - position);
    position = std::min(end + 1, bytes.size());
    ++line_number;
    split_tokens(line, tokens);
    const auto where = [&] { return "PLY header line " + std::to_string(line_number) + ": "; };
    if (line_number == 1) {
      if (tokens.size() != 1 || tokens[0] != "ply") throw Error(context, "not a PLY file (no \"ply\" magic line)");
      continue;
    }
    if (line.find('\0') != std::string_view::npos) throw Error(context, where() + "binary bytes in the header");
    if (tokens.empty()) continue;
    const std::string_view keyword = tokens[0];
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      if (tokens.size() != 3) throw Error(context, where() + "format needs an encoding and a version");
      h.encoding_name = std::string(tokens[1]);
      if (tokens[1] == "ascii") h.encoding = Encoding::kAscii;
      else if (tokens[1] == "binary_little_endian") h.encoding = Encoding::kLittle;
      else if (tokens[1] == "binary_big_endian") h.encoding = Encoding::kBig;
      else throw Error(context, where() + "unknown format \"" + std::string(tokens[1]) + "\"");
      if (tokens[2] != "1.0") throw Error(context, where() + "unsupported PLY version " + std::string(tokens[2]));
      format_seen = true;
    } else if (keyword == "element") {
      if (tokens.size() != 3) throw Error(context, where() + "element needs a name and a count");
      PlyElement e;
      e.name = std::string(tokens[1]);
      if (e.name == "vertex" && std::any_of(h.elements.begin(), h.elements.end(), [](const PlyElement& other) {
            return other.name == "vertex";
          })) {
        throw Error(context, where() + "a second vertex element");
      }
      const auto r = std::from_chars(tokens[2].data(), tokens[2].data() + tokens[2].size(), e.count);
      if (r.ec != std::errc() || r.ptr != tokens[2].data() + tokens[2].size()) {
        throw Error(context, where() + "element count \"" + std::string(tokens[2]) + "\" is not a non-negative integer");
      }
      h.elements.push_back(std::move(e));
    } else if (keyword == "property") {
      if (h.elements.empty()) throw Error(context, where() + "property before any element");
      PlyProperty p;
      if (tokens.size() == 5 && tokens[1] == "list") {
        const auto count_type = scalar_named(tokens[2]);
        const auto item_type = scalar_named(tokens[3]);
        if (!count_type || !item_type || scalar_is_float(*count_type)) {
          throw Error(context, where() + "bad list property types");
        }
        p.is_list = true;
        p.count_type = *count_type;
        p.type = *item_type;
        p.name = std::string(tokens[4]);
      } else if (tokens.size() == 3) {
        const auto type = scalar_named(tokens[1]);
        if (!type) throw Error(context, where() + "unknown property type \"" + std::string(tokens[1]) + "\"");
        p.type = *type;
        p.name = std::string(tokens[2]);
      } else {
        throw Error(context, where() + "malformed property line");
      }
      h.elements.back().properties.push_back(std::move(p));
    } else if (keyword == "end_header") {
      h.data_offset = position;
      break;
    } else {
      throw Error(context, where() + "unknown keyword \"" + std::string(keyword) + "\"");
    }
  }
  if (!format_seen) throw Error(context, "PLY header has no format line");
  return h;
}

struct VertexRoles {
  int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, red = -1, green = -1, blue = -1, intensity = -1;
};

VertexRoles find_roles(const PlyElement& vertex, const std::string& context) {
  VertexRoles r;
  for (std::size_t i = 0; i < vertex.properties.size(); ++i) {
    const PlyProperty& p = vertex.properties[i];
    int* slot = nullptr;
    if (p.name == "x") slot = &r.x;
    else if (p.name == "y") slot = &r.y;
    else if (p.name == "z") slot = &r.z;
    else if (p.name == "nx" || p.name == "normal_x") slot = &r.nx;
    else if (p.name == "ny" || p.name == "normal_y") slot = &r.ny;
    else if (p.name == "nz" || p.name == "normal_z") slot = &r.nz;
    else if (p.name == "red" || p.name == "diffuse_red") slot = &r.red;
    else if (p.name == "green" || p.name == "diffuse_green") slot = &r.green;
    else if (p.name == "blue" || p.name == "diffuse_blue") slot = &r.blue;
    else if (p.name == "intensity" || p.name == "scalar_intensity") slot = &r.intensity;
    if (!slot) continue;
    if (p.is_list) throw Error(context, "PLY vertex property " + p.name + " must not be a list");
    if (*slot >= 0) throw Error(context, "PLY vertex property " + p.name + " appears twice");
    *slot = static_cast<int>(i);
  }
  if (r.x < 0 || r.y < 0 || r.z < 0) throw Error(context, "PLY vertex element has no x y z properties");
  return r;
}

std::uint8_t colour_channel(double v, Scalar type) {
  // 8-bit channels are the norm; float channels are taken as 0..1, 16-bit as 0..65535.
  if (scalar_is_float(type)) v *= 255.0;
  else if (type == Scalar::kUint16) v /= 257.0;
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0l, 255l));
}

// Reads the elements in order, calling on_vertex(values) for each vertex with one double per scalar property.
class DataReader {
 public:
  DataReader(std::string_view data, const PlyHeader& h, const std::string& context)
      : data_(data), header_(h), context_(context) {}

  template <typename OnVertex>
  void read(OnVertex&& on_vertex) {
    std::vector<double> values;
    for (const PlyElement& e : header_.elements) {
      if (e.properties.empty()) continue;  // an element without properties occupies no data
      const bool is_vertex = e.name == "vertex";
      for (std::size_t i = 0; i < e.count; ++i) {
        values.clear();
        if (header_.encoding == Encoding::kAscii) {
          read_ascii_instance(e, i, values);
        } else {
          read_binary_instance(e, i, values);
        }
        if (is_vertex) on_vertex(values);
      }
    }
    check_trailing();
  }

 private:
  [[noreturn]] void truncated(const PlyElement& e, std::size_t i) const {
    throw Error(context_, "PLY data is truncated: " + e.name + " " + std::to_string(i) + " of " +
                              std::to_string(e.count) + " is incomplete (the header declares more than the file holds)");
  }

  void read_binary_instance(const PlyElement& e, std::size_t i, std::vector<double>& values) {
    const bool big = header_.encoding == Encoding::kBig;
    const auto* base = reinterpret_cast<const unsigned char*>(data_.data());
    for (const PlyProperty& p : e.properties) {
      if (p.is_list) {
        const std::size_t count_size = scalar_size(p.count_type);
        if (data_.size() - position_ < count_size) truncated(e, i);
        const double count = load_scalar(base + position_, p.count_type, big);
        position_ += count_size;
        if (count < 0) throw Error(context_, "PLY data: negative list length in " + e.name + " " + std::to_string(i));
        const std::size_t bytes = static_cast<std::size_t>(count) * scalar_size(p.type);
        if (data_.size() - position_ < bytes) truncated(e, i);
        position_ += bytes;
        values.push_back(0);  // lists are skipped; keep the index of later properties
      } else {
        const std::size_t size = scalar_size(p.type);
        if (data_.size() - position_ < size) truncated(e, i);
        values.push_back(load_scalar(base + position_, p.type, big));
        position_ += size;
      }
    }
  }

  void read_ascii_instance(const PlyElement& e, std::size_t i, std::vector<double>& values) {
    std::string_view line;
    do {
      if (position_ >= data_.size()) truncated(e, i);
      std::size_t end = data_.find('\n', position_);
      if (end == std::string_view::npos) end = data_.size();
      line = data_.substr(position_, end - position_);
      position_ = end + 1;
      ++line_;
      split_tokens(line, tokens_);
    } while (tokens_.empty());
    std::size_t t = 0;
    auto next = [&](Scalar type, const std::string& name) {
      if (t >= tokens_.size()) {
        throw Error(context_, "PLY data line " + std::to_string(line_) + ": too few values for " + e.name);
      }
      double v = 0;
      if (!parse_scalar(tokens_[t], type, v)) {
        throw Error(context_, "PLY data line " + std::to_string(line_) + ": \"" + std::string(tokens_[t]) +
                                  "\" is not a valid value for property " + name);
      }
      ++t;
      return v;
    };
    for (const PlyProperty& p : e.properties) {
      if (p.is_list) {
        const double count = next(p.count_type, p.name);
        if (count < 0) throw Error(context_, "PLY data line " + std::to_string(line_) + ": negative list length");
        for (std::size_t k = 0; k < static_cast<std::size_t>(count); ++k) next(p.type, p.name);
        values.push_back(0);
      } else {
        values.push_back(next(p.type, p.name));
      }
    }
    if (t != tokens_.size()) {
      throw Error(context_, "PLY data line " + std::to_string(line_) + " has " + std::to_string(tokens_.size()) +
                                " values, the header declares " + std::to_string(t) + " for " + e.name);
    }
  }

  // Whitespace or NUL padding after the last element is harmless; anything else means the counts are wrong.
  void check_trailing() const {
    for (std::size_t k = position_; k < data_.size(); ++k) {
      const char c = data_[k];
      if (c != '\n' && c != '\r' && c != ' ' && c != '\t' && c != '\0') {
        throw Error(context_, "PLY data continues after the " + std::to_string(total()) +
                                  " elements the header declares (" + std::to_string(data_.size() - position_) +
                                  " extra bytes)");
      }
    }
  }

  std::size_t total() const {
    std::size_t n = 0;
    for (const PlyElement& e : header_.elements) n += e.count;
    return n;
  }

  std::string_view data_;
  const PlyHeader& header_;
  const std::string& context_;
  std::size_t position_ = 0;
  std::size_t line_ = 0;
  std::vector<std::string_view> tokens_;
};

void append_bytes(std::string& out, std::uint64_t bits, std::size_t size) {
  unsigned char b[8];
  store_bits(b, bits, size);
  out.append(reinterpret_cast<const char*>(b), size);
}

}  // namespace

PointCloud parse_ply(std::string_view bytes, const std::string& context, PointCloudFileInfo* info) {
  const PlyHeader h = parse_header(bytes, context);
  const auto vertex = std::find_if(h.elements.begin(), h.elements.end(), [](const PlyElement& e) {
    return e.name == "vertex";
  });
  if (vertex == h.elements.end()) throw Error(context, "PLY file has no vertex element");
  const VertexRoles r = find_roles(*vertex, context);
  const std::size_t n = vertex->count;
  // Guard the allocation against a count no file of this size can hold (at least one byte per vertex value).
  if (n > bytes.size()) {
    throw Error(context, "PLY header declares " + std::to_string(n) + " vertices, more than the file can hold");
  }
  PointCloud cloud;
  cloud.points.reserve(n);
  const bool normals = r.nx >= 0 && r.ny >= 0 && r.nz >= 0;
  const bool colors = r.red >= 0 && r.green >= 0 && r.blue >= 0;
  const bool intensity = r.intensity >= 0;
  const auto& props = vertex->properties;
  DataReader reader(bytes.substr(h.data_offset), h, context);
  reader.read([&](const std::vector<double>& v) {
    auto f = [&](int i) { return static_cast<float>(v[static_cast<std::size_t>(i)]); };
    cloud.points.emplace_back(f(r.x), f(r.y), f(r.z));
    if (normals) cloud.normals.emplace_back(f(r.nx), f(r.ny), f(r.nz));
    if (intensity) cloud.intensities.push_back(f(r.intensity));
    if (colors) {
      auto channel = [&](int i) {
        return colour_channel(v[static_cast<std::size_t>(i)], props[static_cast<std::size_t>(i)].type);
      };
      cloud.colors.push_back({channel(r.red), channel(r.green), channel(r.blue)});
    }
  });
  cloud.width = cloud.points.size();
  cloud.height = 1;
  const std::size_t dropped = finish_decoded_cloud(cloud);
  if (info) {
    info->format = "ply";
    info->encoding = h.encoding_name;
    info->fields.clear();
    for (const PlyProperty& p : props) info->fields.push_back(p.name);
    info->width = n;
    info->height = 1;
    info->points_in_file = n;
    info->dropped_non_finite = dropped;
  }
  return cloud;
}

std::string format_ply(const PointCloud& input, PlyEncoding encoding) {
  PointCloud cloud = writable_cloud(input, "format_ply");
  if (cloud.organized()) cloud = drop_invalid(cloud);
  const std::size_t n = cloud.size();
  const bool normals = cloud.has_normals(), colors = cloud.has_colors(), intensity = cloud.has_intensities();
  std::string out = "ply\nformat " + to_string(encoding) + " 1.0\ncomment written by recal\nelement vertex " +
                    std::to_string(n) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (intensity) out += "property float intensity\n";
  out += "end_header\n";
  const bool ascii = encoding == PlyEncoding::kAscii;
  out.reserve(out.size() + n * (ascii ? 64 : 40));
  auto put_float = [&](float f, bool first) {
    if (ascii) {
      if (!first) out += ' ';
      append_float(out, f);
    } else {
      append_bytes(out, float_bits(f), 4);
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) put_float(cloud.points[i][a], a == 0);
    if (normals) {
      for (int a = 0; a < 3; ++a) put_float(cloud.normals[i][a], false);
    }
    if (colors) {
      for (std::uint8_t c : cloud.colors[i]) {
        if (ascii) {
          out += ' ';
          append_integer(out, c);
        } else {
          out.push_back(static_cast<char>(c));
        }
      }
    }
    if (intensity) put_float(cloud.intensities[i], false);
    if (ascii) out += '\n';
  }
  return out;
}

}  // namespace recal
