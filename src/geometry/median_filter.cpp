// 3x3 median of valid depths: the study's noise suppression for lifting IR keypoints to 3D.

#include <algorithm>
#include <array>
#include <string>

#include "recal/core/error.hpp"
#include "recal/geometry/filters.hpp"

namespace recal {

namespace {

void check_min_valid(int min_valid) {
  if (min_valid < 1 || min_valid > 9) {
    throw Error("median filter: min_valid must lie in [1, 9], got " + std::to_string(min_valid), ErrorKind::kUsage);
  }
}

// The code written for pixels the filter invalidates: the calibration's first invalid code, or 0 / 65535 when the
// depth range excludes them.
std::uint16_t invalid_code(const Calibration& calibration) {
  if (!calibration.invalid_depth_values.empty()) return calibration.invalid_depth_values.front();
  for (std::uint16_t code : {std::uint16_t{0}, std::uint16_t{65535}}) {
    if (!calibration.is_valid_depth(code)) return code;
  }
  throw Error("median_filter_depth: the calibration treats every depth code as valid, so no pixel can be marked "
              "invalid (give invalid_depth_values or depth_range_m)",
              ErrorKind::kUsage);
}

// Lower median of the valid codes in the window of (u, v) clipped to the image, or false for fewer than min_valid.
template <class IsValid>
bool window_median(const DepthImage& depth, int u, int v, int min_valid, const IsValid& is_valid,
                   std::uint16_t& out) {
  std::array<std::uint16_t, 9> values{};
  int n = 0;
  const int v0 = std::max(0, v - 1), v1 = std::min(depth.height - 1, v + 1);
  const int u0 = std::max(0, u - 1), u1 = std::min(depth.width - 1, u + 1);
  for (int y = v0; y <= v1; ++y) {
    const std::uint16_t* row = depth.pixels.data() + depth.index(0, y);
    for (int x = u0; x <= u1; ++x) {
      const std::uint16_t raw = row[x];
      if (!is_valid(raw)) continue;
      // Insertion keeps values sorted: at most nine, so this beats any general sort.
      int j = n++;
      for (; j > 0 && values[static_cast<std::size_t>(j - 1)] > raw; --j) {
        values[static_cast<std::size_t>(j)] = values[static_cast<std::size_t>(j - 1)];
      }
      values[static_cast<std::size_t>(j)] = raw;
    }
  }
  if (n < min_valid) return false;
  out = values[static_cast<std::size_t>((n - 1) / 2)];
  return true;
}

void check_depth(const DepthImage& depth, const char* what) {
  if (depth.width < 0 || depth.height < 0 ||
      depth.size() != static_cast<std::size_t>(depth.width) * static_cast<std::size_t>(depth.height)) {
    throw Error(std::string(what) + ": depth image size does not match its pixel count", ErrorKind::kUsage);
  }
}

}  // namespace

DepthImage median_filter_depth(const DepthImage& depth, const Calibration& calibration, int min_valid) {
  check_min_valid(min_valid);
  check_depth(depth, "median_filter_depth");
  const std::uint16_t invalid = invalid_code(calibration);
  // Validity of each code once, not per window element.
  std::vector<std::uint8_t> valid_code(65536);
  for (std::size_t raw = 0; raw < valid_code.size(); ++raw) {
    valid_code[raw] = calibration.is_valid_depth(static_cast<std::uint16_t>(raw)) ? 1 : 0;
  }
  const auto is_valid = [&valid_code](std::uint16_t raw) { return valid_code[raw] != 0; };
  DepthImage out = depth;
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const std::size_t i = depth.index(u, v);
      if (!is_valid(depth.pixels[i])) continue;  // invalid stays invalid, with its own code
      std::uint16_t median = 0;
      out.pixels[i] = window_median(depth, u, v, min_valid, is_valid, median) ? median : invalid;
    }
  }
  return out;
}

std::optional<std::uint16_t> median_depth_3x3(const DepthImage& depth, const Calibration& calibration, int u, int v,
                                              int min_valid) {
  check_min_valid(min_valid);
  check_depth(depth, "median_depth_3x3");
  if (!depth.contains(u, v)) {
    throw Error("median_depth_3x3: pixel (" + std::to_string(u) + ", " + std::to_string(v) + ") is outside the " +
                    std::to_string(depth.width) + "x" + std::to_string(depth.height) + " image",
                ErrorKind::kUsage);
  }
  std::uint16_t median = 0;
  const auto is_valid = [&calibration](std::uint16_t raw) { return calibration.is_valid_depth(raw); };
  if (!window_median(depth, u, v, min_valid, is_valid, median)) return std::nullopt;
  return median;
}

}  // namespace recal
