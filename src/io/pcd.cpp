// PCD, PCL's point cloud format (pointclouds.org "The PCD (Point Cloud Data) file format", versions .5 - 0.7).
//
// Header: one "KEYWORD values" line each for VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS,
// and last DATA (ascii | binary | binary_compressed); '#' lines are comments. Data:
//   ascii              one point per line, COUNT values per field, in FIELDS order;
//   binary             points packed back to back, each field SIZE x COUNT bytes, little endian;
//   binary_compressed  uint32 compressed size, uint32 uncompressed size, then LZF data that decompresses to the
//                      fields one after another (all x, then all y, ...): a structure of arrays.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

#include "cloud_finish.hpp"
#include "recal/core/error.hpp"
#include "recal/io/lzf.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "scalar_codec.hpp"

namespace recal {
namespace {

using namespace io_detail;

struct PcdField {
  std::string name;
  std::size_t size = 0;
  char type = 0;  // 'I', 'U' or 'F'
  std::size_t count = 1;
  std::size_t offset = 0;  // bytes into a packed point
  Scalar scalar = Scalar::kFloat32;
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t width = 0, height = 0, points = 0;
  std::string data;
  std::size_t data_offset = 0;  // first byte after the DATA line
  std::size_t point_size = 0;   // bytes per packed point
  std::size_t values_per_point = 0;
  std::optional<Eigen::Matrix<double, 7, 1>> viewpoint;  // tx ty tz qw qx qy qz, when the header has the line
};

std::optional<Scalar> scalar_of(char type, std::size_t size) {
  switch (type) {
    case 'I':
      if (size == 1) return Scalar::kInt8;
      if (size == 2) return Scalar::kInt16;
      if (size == 4) return Scalar::kInt32;
      break;
    case 'U':
      if (size == 1) return Scalar::kUint8;
      if (size == 2) return Scalar::kUint16;
      if (size == 4) return Scalar::kUint32;
      break;
    case 'F':
      if (size == 4) return Scalar::kFloat32;
      if (size == 8) return Scalar::kFloat64;
      break;
    default: break;
  }
  return std::nullopt;  // 8-byte integers are legal PCD but exceed double precision; recal does not read them
}

std::size_t parse_count(std::string_view token, const std::string& keyword, const std::string& context) {
  std::size_t value = 0;
  const auto r = std::from_chars(token.data(), token.data() + token.size(), value);
  if (r.ec != std::errc() || r.ptr != token.data() + token.size()) {
    throw Error(context, "PCD header: " + keyword + " value \"" + std::string(token) + "\" is not a non-negative integer");
  }
  return value;
}

PcdHeader parse_header(std::string_view bytes, const std::string& context) {
  PcdHeader h;
  std::vector<std::string_view> sizes, types, counts;
  std::optional<std::size_t> width, height, points;
  std::set<std::string> seen;
  std::vector<std::string_view> tokens;
  std::size_t position = 0;
  bool fields_seen = false;
  for (;;) {
    if (position >= bytes.size()) {
      throw Error(context, position == 0 ? "empty file, expected a PCD point cloud"
                                         : "PCD header has no DATA line (not a PCD file, or the header is truncated)");
    }
    std::size_t end = bytes.find('\n', position);
    if (end == std::string_view::npos) end = bytes.size();
    const std::string_view line = bytes.substr(position, end - position);
    position = std::min(end + 1, bytes.size());
    if (line.find('\0') != std::string_view::npos) {
      throw Error(context, "not a PCD file (binary bytes in the header)");
    }
    split_tokens(line, tokens);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const std::string keyword(tokens[0]);
    if (!seen.insert(keyword).second) throw Error(context, "PCD header: " + keyword + " appears twice");
    const std::vector<std::string_view> values(tokens.begin() + 1, tokens.end());
    auto one_value = [&]() {
      if (values.size() != 1) throw Error(context, "PCD header: " + keyword + " needs exactly one value");
      return parse_count(values[0], keyword, context);
    };
    if (keyword == "VERSION") {
      if (values.size() != 1) throw Error(context, "PCD header: VERSION needs one value");
    } else if (keyword == "FIELDS") {
      if (values.empty()) throw Error(context, "PCD header: FIELDS lists no field");
      for (std::string_view v : values) h.fields.push_back(PcdField{std::string(v)});
      fields_seen = true;
    } else if (keyword == "SIZE") {
      sizes = values;
    } else if (keyword == "TYPE") {
      types = values;
    } else if (keyword == "COUNT") {
      counts = values;
    } else if (keyword == "WIDTH") {
      width = one_value();
    } else if (keyword == "HEIGHT") {
      height = one_value();
    } else if (keyword == "POINTS") {
      points = one_value();
    } else if (keyword == "VIEWPOINT") {
      if (values.size() != 7) throw Error(context, "PCD header: VIEWPOINT needs 7 values (tx ty tz qw qx qy qz)");
      Eigen::Matrix<double, 7, 1> viewpoint;
      for (std::size_t k = 0; k < 7; ++k) {
        double& d = viewpoint(static_cast<Eigen::Index>(k));
        if (!parse_scalar(values[k], Scalar::kFloat64, d) || !std::isfinite(d)) {
          throw Error(context, "PCD header: VIEWPOINT value \"" + std::string(values[k]) + "\" is not a finite number");
        }
      }
      h.viewpoint = viewpoint;
    } else if (keyword == "DATA") {
      if (values.size() != 1) throw Error(context, "PCD header: DATA needs one value");
      h.data = std::string(values[0]);
      h.data_offset = position;
      break;
    } else {
      throw Error(context, seen.size() == 1 ? "not a PCD file (first line \"" + std::string(line.substr(0, 40)) + "\")"
                                            : "PCD header: unknown line \"" + std::string(line.substr(0, 40)) + "\"");
    }
  }
  if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed") {
    throw Error(context, "PCD header: unknown DATA encoding \"" + h.data + "\" (ascii, binary or binary_compressed)");
  }
  if (!fields_seen) throw Error(context, "PCD header: missing FIELDS");
  const std::size_t nf = h.fields.size();
  if (sizes.empty()) throw Error(context, "PCD header: missing SIZE");
  if (types.empty()) throw Error(context, "PCD header: missing TYPE");
  auto check_length = [&](const std::vector<std::string_view>& v, const char* keyword) {
    if (v.size() != nf) {
      throw Error(context, std::string("PCD header: ") + keyword + " has " + std::to_string(v.size()) +
                               " values but FIELDS names " + std::to_string(nf));
    }
  };
  check_length(sizes, "SIZE");
  check_length(types, "TYPE");
  if (!counts.empty()) check_length(counts, "COUNT");
  if (!width) throw Error(context, "PCD header: missing WIDTH");
  if (!height) height = 1;  // .5 files may leave it out
  if (*height == 0) throw Error(context, "PCD header: HEIGHT must be at least 1");
  if (*width > 0 && *height > std::numeric_limits<std::uint32_t>::max() / *width) {
    throw Error(context, "PCD header: WIDTH x HEIGHT is implausibly large");
  }
  h.width = *width;
  h.height = *height;
  h.points = points.value_or(h.width * h.height);
  if (h.points != h.width * h.height) {
    throw Error(context, "PCD header: POINTS " + std::to_string(h.points) + " != WIDTH x HEIGHT (" +
                             std::to_string(h.width) + " x " + std::to_string(h.height) + ")");
  }
  std::set<std::string> names;
  for (std::size_t f = 0; f < nf; ++f) {
    PcdField& field = h.fields[f];
    field.size = parse_count(sizes[f], "SIZE", context);
    if (types[f].size() != 1) throw Error(context, "PCD header: TYPE \"" + std::string(types[f]) + "\" is not I, U or F");
    field.type = types[f][0];
    field.count = counts.empty() ? 1 : parse_count(counts[f], "COUNT", context);
    if (field.count == 0 || field.count > 65536) {
      throw Error(context, "PCD header: COUNT of field " + field.name + " must be in [1, 65536]");
    }
    const auto scalar = scalar_of(field.type, field.size);
    if (!scalar) {
      throw Error(context, "PCD header: field " + field.name + " has TYPE " + std::string(1, field.type) + " SIZE " +
                               std::to_string(field.size) + ", which recal cannot read (I/U 1, 2, 4; F 4, 8)");
    }
    field.scalar = *scalar;
    field.offset = h.point_size;
    h.point_size += field.size * field.count;
    h.values_per_point += field.count;
    if (field.name != "_" && !names.insert(field.name).second) {
      throw Error(context, "PCD header: field " + field.name + " appears twice in FIELDS");
    }
  }
  return h;
}

// Where each field recal uses sits in a point, or -1.
struct Roles {
  int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, rgb = -1, intensity = -1;
};

Roles find_roles(const PcdHeader& h, const std::string& context) {
  Roles r;
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    const PcdField& field = h.fields[f];
    int* slot = nullptr;
    const std::string& n = field.name;
    if (n == "x") slot = &r.x;
    else if (n == "y") slot = &r.y;
    else if (n == "z") slot = &r.z;
    else if (n == "normal_x") slot = &r.nx;
    else if (n == "normal_y") slot = &r.ny;
    else if (n == "normal_z") slot = &r.nz;
    else if (n == "rgb" || n == "rgba") slot = &r.rgb;
    else if (n == "intensity") slot = &r.intensity;
    if (!slot) continue;
    if (*slot >= 0) throw Error(context, "PCD header: both rgb and rgba are present");
    if (field.count != 1) throw Error(context, "PCD header: field " + n + " must have COUNT 1");
    if (slot == &r.rgb && field.size != 4) throw Error(context, "PCD header: field " + n + " must have SIZE 4 (packed colour)");
    *slot = static_cast<int>(f);
  }
  if (r.x < 0 || r.y < 0 || r.z < 0) throw Error(context, "PCD has no x y z fields");
  return r;
}

Rgb8 unpack_rgb(std::uint32_t packed) {
  return {static_cast<std::uint8_t>(packed >> 16), static_cast<std::uint8_t>(packed >> 8),
          static_cast<std::uint8_t>(packed)};
}

PointCloud allocate(const PcdHeader& h, const Roles& r) {
  PointCloud cloud;
  cloud.points.resize(h.points);
  if (r.nx >= 0 && r.ny >= 0 && r.nz >= 0) cloud.normals.resize(h.points);
  if (r.rgb >= 0) cloud.colors.resize(h.points);
  if (r.intensity >= 0) cloud.intensities.resize(h.points);
  cloud.width = h.width;
  cloud.height = h.height;
  return cloud;
}

// Binary and binary_compressed: the same decoding, with a different place for value (point i, field f).
template <typename Locate>
void decode_binary(const PcdHeader& h, const Roles& r, PointCloud& cloud, Locate&& locate) {
  auto value = [&](std::size_t i, int f) {
    return static_cast<float>(load_scalar(locate(i, static_cast<std::size_t>(f)), h.fields[static_cast<std::size_t>(f)].scalar, false));
  };
  for (std::size_t i = 0; i < h.points; ++i) {
    cloud.points[i] = {value(i, r.x), value(i, r.y), value(i, r.z)};
    if (!cloud.normals.empty()) cloud.normals[i] = {value(i, r.nx), value(i, r.ny), value(i, r.nz)};
    if (!cloud.intensities.empty()) cloud.intensities[i] = value(i, r.intensity);
    if (!cloud.colors.empty()) {
      cloud.colors[i] = unpack_rgb(static_cast<std::uint32_t>(load_bits(locate(i, static_cast<std::size_t>(r.rgb)), 4, false)));
    }
  }
}

void decode_ascii(std::string_view data, const PcdHeader& h, const Roles& r, PointCloud& cloud,
                  const std::string& context) {
  // Index of each field's first value on a line.
  std::vector<std::size_t> first_value(h.fields.size());
  for (std::size_t f = 0, k = 0; f < h.fields.size(); k += h.fields[f].count, ++f) first_value[f] = k;
  std::vector<std::string_view> tokens;
  std::size_t point = 0, position = 0, line_number = 0;
  while (position < data.size()) {
    std::size_t end = data.find('\n', position);
    if (end == std::string_view::npos) end = data.size();
    const std::string_view line = data.substr(position, end - position);
    position = end + 1;
    ++line_number;
    split_tokens(line, tokens);
    if (tokens.empty()) continue;
    if (point == h.points) {
      throw Error(context, "PCD data has more than the " + std::to_string(h.points) + " points the header declares");
    }
    if (tokens.size() != h.values_per_point) {
      throw Error(context, "PCD data line " + std::to_string(line_number) + " has " + std::to_string(tokens.size()) +
                               " values, the header declares " + std::to_string(h.values_per_point));
    }
    auto value = [&](int f) {
      const PcdField& field = h.fields[static_cast<std::size_t>(f)];
      const std::string_view token = tokens[first_value[static_cast<std::size_t>(f)]];
      double v = 0;
      if (!parse_scalar(token, field.scalar, v)) {
        throw Error(context, "PCD data line " + std::to_string(line_number) + ": \"" + std::string(token) +
                                 "\" is not a valid " + std::string(1, field.type) + std::to_string(field.size) +
                                 " value for field " + field.name);
      }
      return static_cast<float>(v);
    };
    cloud.points[point] = {value(r.x), value(r.y), value(r.z)};
    if (!cloud.normals.empty()) cloud.normals[point] = {value(r.nx), value(r.ny), value(r.nz)};
    if (!cloud.intensities.empty()) cloud.intensities[point] = value(r.intensity);
    if (!cloud.colors.empty()) {
      // Packed colour: writers print the 32 bits as an unsigned integer (PCL does, even for TYPE F); a float text
      // (TYPE F written as a number) is read as that float's bits.
      const std::string_view token = tokens[first_value[static_cast<std::size_t>(r.rgb)]];
      double v = 0;
      std::uint32_t bits = 0;
      if (parse_scalar(token, Scalar::kUint32, v)) {
        bits = static_cast<std::uint32_t>(v);
      } else if (h.fields[static_cast<std::size_t>(r.rgb)].type == 'F' && parse_scalar(token, Scalar::kFloat32, v)) {
        bits = float_bits(static_cast<float>(v));
      } else {
        throw Error(context, "PCD data line " + std::to_string(line_number) + ": \"" + std::string(token) +
                                 "\" is not a packed colour");
      }
      cloud.colors[point] = unpack_rgb(bits);
    }
    ++point;
  }
  if (point != h.points) {
    throw Error(context, "PCD data has " + std::to_string(point) + " points, the header declares " +
                             std::to_string(h.points) + " (truncated file?)");
  }
}

std::uint32_t read_u32(std::string_view bytes, std::size_t offset) {
  return static_cast<std::uint32_t>(load_bits(reinterpret_cast<const unsigned char*>(bytes.data()) + offset, 4, false));
}

}  // namespace

PointCloud parse_pcd(std::string_view bytes, const std::string& context, PointCloudFileInfo* info) {
  const PcdHeader h = parse_header(bytes, context);
  const Roles roles = find_roles(h, context);
  const std::string_view data = bytes.substr(h.data_offset);
  const std::size_t expected = h.points * h.point_size;
  // Each ascii value takes at least one character and a separator; checked before allocating for the points.
  if (h.data == "ascii" && h.points * h.values_per_point > data.size()) {
    throw Error(context, "PCD header declares " + std::to_string(h.points) + " points, more than the " +
                             std::to_string(data.size()) + " bytes of ascii data can hold (truncated file?)");
  }
  PointCloud cloud = h.data == "ascii" ? allocate(h, roles) : PointCloud{};
  if (h.data == "ascii") {
    decode_ascii(data, h, roles, cloud, context);
  } else if (h.data == "binary") {
    if (data.size() != expected) {
      throw Error(context, "PCD binary data is " + std::to_string(data.size()) + " bytes, the header declares " +
                               std::to_string(h.points) + " points of " + std::to_string(h.point_size) + " bytes = " +
                               std::to_string(expected) + (data.size() < expected ? " (truncated file?)" : ""));
    }
    cloud = allocate(h, roles);
    const auto* base = reinterpret_cast<const unsigned char*>(data.data());
    decode_binary(h, roles, cloud, [&](std::size_t i, std::size_t f) {
      return base + i * h.point_size + h.fields[f].offset;
    });
  } else {
    if (data.size() < 8) throw Error(context, "PCD binary_compressed data is truncated (no size words)");
    const std::uint32_t compressed_size = read_u32(data, 0);
    const std::uint32_t uncompressed_size = read_u32(data, 4);
    if (uncompressed_size != expected) {
      throw Error(context, "PCD binary_compressed data decompresses to " + std::to_string(uncompressed_size) +
                               " bytes, the header declares " + std::to_string(h.points) + " points of " +
                               std::to_string(h.point_size) + " bytes = " + std::to_string(expected));
    }
    // PCL pads the file after the compressed block; fewer bytes than announced is truncation.
    if (data.size() - 8 < compressed_size) {
      throw Error(context, "PCD binary_compressed data is truncated (" + std::to_string(data.size() - 8) +
                               " of " + std::to_string(compressed_size) + " compressed bytes present)");
    }
    // One LZF back reference (at most 3 bytes) expands to at most 264 bytes.
    if (expected / 88 > compressed_size + 1) {
      throw Error(context, "PCD binary_compressed sizes are inconsistent (" + std::to_string(compressed_size) +
                               " compressed bytes cannot expand to " + std::to_string(expected) + ")");
    }
    const std::string raw = lzf_decompress(data.substr(8, compressed_size), expected, context);
    cloud = allocate(h, roles);
    const auto* base = reinterpret_cast<const unsigned char*>(raw.data());
    decode_binary(h, roles, cloud, [&](std::size_t i, std::size_t f) {
      const PcdField& field = h.fields[f];
      return base + field.offset * h.points + i * field.size * field.count;
    });
  }
  const std::size_t dropped = finish_decoded_cloud(cloud);
  if (info) {
    info->format = "pcd";
    info->encoding = h.data;
    info->fields.clear();
    for (const PcdField& f : h.fields) info->fields.push_back(f.name);
    info->width = h.width;
    info->height = h.height;
    info->points_in_file = h.points;
    info->dropped_non_finite = dropped;
    info->viewpoint.reset();
    if (h.viewpoint) {
      const Eigen::Matrix<double, 7, 1>& v = *h.viewpoint;
      Eigen::Isometry3d sensor = Eigen::Isometry3d::Identity();
      sensor.translation() = v.head<3>();
      const Eigen::Quaterniond q(v(3), v(4), v(5), v(6));
      if (q.norm() > 0) sensor.linear() = q.normalized().toRotationMatrix();
      info->viewpoint = sensor;
    }
  }
  return cloud;
}

std::string format_pcd(const PointCloud& input, PcdEncoding encoding) {
  const PointCloud cloud = writable_cloud(input, "format_pcd");
  const std::size_t n = cloud.size();
  const bool normals = cloud.has_normals(), colors = cloud.has_colors(), intensity = cloud.has_intensities();
  // One column per float value; the packed colour is a 32-bit word with alpha 255.
  std::string fields = "x y z", sizes = "4 4 4", types = "F F F", counts = "1 1 1";
  if (normals) fields += " normal_x normal_y normal_z", sizes += " 4 4 4", types += " F F F", counts += " 1 1 1";
  if (colors) fields += " rgb", sizes += " 4", types += " F", counts += " 1";
  if (intensity) fields += " intensity", sizes += " 4", types += " F", counts += " 1";
  const std::size_t width = cloud.organized() ? cloud.width : n, height = cloud.organized() ? cloud.height : 1;
  std::string out = "# .PCD v0.7 - Point Cloud Data file format (written by recal)\nVERSION 0.7\nFIELDS " + fields +
                    "\nSIZE " + sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + std::to_string(width) +
                    "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
                    "\nDATA " + to_string(encoding) + "\n";
  // The columns in file order as 32-bit words (floats as their bits), column-major.
  const std::size_t column_count = 3 + (normals ? 3 : 0) + (colors ? 1 : 0) + (intensity ? 1 : 0);
  std::vector<std::uint32_t> words(column_count * n);
  const std::uint32_t nan_bits = float_bits(std::numeric_limits<float>::quiet_NaN());
  std::size_t column = 0;
  auto fill = [&](auto&& word_of) {
    std::uint32_t* w = words.data() + column * n;
    for (std::size_t i = 0; i < n; ++i) w[i] = word_of(i);
    ++column;
  };
  for (int a = 0; a < 3; ++a) {
    fill([&](std::size_t i) { return cloud.is_valid(i) ? float_bits(cloud.points[i][a]) : nan_bits; });
  }
  if (normals) {
    for (int a = 0; a < 3; ++a) fill([&](std::size_t i) { return float_bits(cloud.normals[i][a]); });
  }
  const std::size_t rgb_column = colors ? column : std::numeric_limits<std::size_t>::max();
  if (colors) {
    fill([&](std::size_t i) {
      const Rgb8& c = cloud.colors[i];
      return (0xffu << 24) | (std::uint32_t{c[0]} << 16) | (std::uint32_t{c[1]} << 8) | std::uint32_t{c[2]};
    });
  }
  if (intensity) fill([&](std::size_t i) { return float_bits(cloud.intensities[i]); });
  if (encoding == PcdEncoding::kAscii) {
    out.reserve(out.size() + n * column_count * 12);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < column_count; ++c) {
        if (c) out += ' ';
        const std::uint32_t bits = words[c * n + i];
        if (c == rgb_column) {
          append_integer(out, bits);
        } else {
          append_float(out, bits_float(bits));
        }
      }
      out += '\n';
    }
    return out;
  }
  const std::size_t stride = 4 * column_count;
  std::string data(n * stride, '\0');
  auto* d = reinterpret_cast<unsigned char*>(data.data());
  for (std::size_t c = 0; c < column_count; ++c) {
    for (std::size_t i = 0; i < n; ++i) {
      // binary: point-major; binary_compressed: column-major, which is what makes the columns compress.
      const std::size_t at = encoding == PcdEncoding::kBinary ? i * stride + 4 * c : (c * n + i) * 4;
      store_bits(d + at, words[c * n + i], 4);
    }
  }
  if (encoding == PcdEncoding::kBinary) return out + data;
  if (data.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw Error("format_pcd: a binary_compressed PCD holds at most 4 GiB of point data", ErrorKind::kUsage);
  }
  const std::string compressed = lzf_compress(data);
  unsigned char sizes_words[8];
  store_bits(sizes_words, compressed.size(), 4);
  store_bits(sizes_words + 4, data.size(), 4);
  out.append(reinterpret_cast<const char*>(sizes_words), 8);
  return out + compressed;
}

}  // namespace recal
