// Voxel-grid downsampling by sorting points on their voxel key.
//
// Each usable point gets an integer voxel coordinate floor(p / voxel) (relative to the cloud's smallest one, packed
// into as few bits as the extent needs). The key is shifted up and the point's index put in the low bits, and one
// array of 64-bit words is sorted by an LSD radix sort on the key bits only: stable, so points stay in input order
// within a voxel, and linear in the number of points (no tree or hash map). Runs of equal keys are then averaged
// in one sequential pass. When key and index do not fit 64 bits together (huge extent over tiny voxels), pairs
// are sorted with std::sort instead: same order, slower.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "recal/core/error.hpp"
#include "recal/geometry/filters.hpp"

namespace recal {

namespace {

int bit_width(std::uint64_t x) {
  int bits = 0;
  while (x != 0) {
    ++bits;
    x >>= 1;
  }
  return bits;
}

// Stable LSD radix sort of `words` on bits [low, low + bits), 11 bits per pass. All digit histograms come from one
// read pass; a pass whose digit is the same for every word is skipped.
void radix_sort_bits(std::vector<std::uint64_t>& words, int low, int bits) {
  constexpr int kDigit = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigit;
  const int passes = (bits + kDigit - 1) / kDigit;
  if (passes == 0) return;
  std::vector<std::array<std::size_t, kBuckets>> histograms(static_cast<std::size_t>(passes));
  for (auto& h : histograms) h.fill(0);
  constexpr std::uint64_t kMask = kBuckets - 1;
  for (std::uint64_t w : words) {
    const std::uint64_t digits = w >> low;
    for (int p = 0; p < passes; ++p) ++histograms[static_cast<std::size_t>(p)][(digits >> (p * kDigit)) & kMask];
  }
  std::vector<std::uint64_t> buffer(words.size());
  for (int p = 0; p < passes; ++p) {
    auto& offsets = histograms[static_cast<std::size_t>(p)];
    if (std::find(offsets.begin(), offsets.end(), words.size()) != offsets.end()) continue;  // one digit value
    std::size_t sum = 0;
    for (std::size_t& o : offsets) sum += std::exchange(o, sum);
    const int shift = low + p * kDigit;
    for (std::uint64_t w : words) buffer[offsets[(w >> shift) & kMask]++] = w;
    words.swap(buffer);
  }
}

// floor() for the voxel coordinate without a libm call (no SSE4.1 round instruction in a portable build).
std::int64_t floor_to_int(double f) {
  const auto i = static_cast<std::int64_t>(f);
  return i - (static_cast<double>(i) > f ? 1 : 0);
}

// Averages runs of equal keys into `out`; key(j) and index(j) give the j-th point in key order.
template <class Key, class Index>
void average_runs(const PointCloud& cloud, std::size_t count, Key key, Index index, PointCloud& out) {
  std::size_t voxels = 0;
  for (std::size_t j = 0; j < count; ++j) voxels += (j == 0 || key(j) != key(j - 1));
  const bool normals = cloud.has_normals(), covariances = cloud.has_covariances();
  const bool intensities = cloud.has_intensities(), colors = cloud.has_colors();
  out.points.reserve(voxels);
  if (normals) out.normals.reserve(voxels);
  if (covariances) out.covariances.reserve(voxels);
  if (intensities) out.intensities.reserve(voxels);
  if (colors) out.colors.reserve(voxels);

  for (std::size_t begin = 0; begin < count;) {
    const std::uint64_t k = key(begin);
    std::size_t end = begin + 1;
    while (end < count && key(end) == k) ++end;
    const double inv = 1.0 / static_cast<double>(end - begin);
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    for (std::size_t j = begin; j < end; ++j) position += cloud.points[static_cast<std::size_t>(index(j))].cast<double>();
    out.points.push_back((position * inv).cast<float>());
    if (normals) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (std::size_t j = begin; j < end; ++j) {
        const Eigen::Vector3f& n = cloud.normals[index(j)];
        if (n.allFinite()) sum += n.cast<double>();
      }
      const double norm = sum.norm();
      out.normals.push_back(norm > 0 ? Eigen::Vector3f((sum / norm).cast<float>())
                                     : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
    }
    if (covariances) {
      Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
      for (std::size_t j = begin; j < end; ++j) sum += cloud.covariances[static_cast<std::size_t>(index(j))].cast<double>();
      out.covariances.push_back((sum * inv).cast<float>());
    }
    if (intensities) {
      double sum = 0;
      for (std::size_t j = begin; j < end; ++j) sum += cloud.intensities[index(j)];
      out.intensities.push_back(static_cast<float>(sum * inv));
    }
    if (colors) {
      std::array<double, 3> sum{};
      for (std::size_t j = begin; j < end; ++j) {
        for (std::size_t ch = 0; ch < 3; ++ch) sum[ch] += cloud.colors[index(j)][ch];
      }
      Rgb8 c{};
      for (std::size_t ch = 0; ch < 3; ++ch) c[ch] = static_cast<std::uint8_t>(std::lround(sum[ch] * inv));
      out.colors.push_back(c);
    }
    begin = end;
  }
}

}  // namespace

PointCloud voxel_grid(const PointCloud& cloud, float voxel_m) {
  if (!(voxel_m > 0) || !std::isfinite(voxel_m)) {
    throw Error("voxel_grid: voxel_m must be positive and finite", ErrorKind::kUsage);
  }
  cloud.check_consistent("voxel_grid input");
  const double inverse = 1.0 / static_cast<double>(voxel_m);
  auto usable = [&cloud](std::size_t i) { return cloud.is_valid(i) && cloud.points[i].allFinite(); };

  // Pass 1: the range of the voxel coordinates (floor is monotonic, so the bounding box of the points suffices).
  Eigen::Vector3f lo_p = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f hi_p = -lo_p;
  std::size_t count = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!usable(i)) continue;
    lo_p = lo_p.cwiseMin(cloud.points[i]);
    hi_p = hi_p.cwiseMax(cloud.points[i]);
    ++count;
  }
  PointCloud out;
  if (count == 0) return out;
  std::array<std::int64_t, 3> lo{};
  std::array<int, 3> bits{};
  int key_bits = 0;
  constexpr double kIndexLimit = 4.0e18;  // voxel coordinates must fit int64
  for (int a = 0; a < 3; ++a) {
    const double f_lo = static_cast<double>(lo_p[a]) * inverse, f_hi = static_cast<double>(hi_p[a]) * inverse;
    if (std::abs(f_lo) > kIndexLimit || std::abs(f_hi) > kIndexLimit) {
      throw Error("voxel_grid: voxel_m too small for the cloud's coordinates", ErrorKind::kUsage);
    }
    const auto axis = static_cast<std::size_t>(a);
    lo[axis] = floor_to_int(f_lo);
    bits[axis] = bit_width(static_cast<std::uint64_t>(floor_to_int(f_hi) - lo[axis]));
    key_bits += bits[axis];
  }
  if (key_bits > 64) {
    throw Error("voxel_grid: voxel_m " + std::to_string(voxel_m) + " m is too small for the cloud's extent",
                ErrorKind::kUsage);
  }
  // Key = (z, y, x) offsets packed from the most significant end: key order is z slowest, x fastest.
  auto key_of = [&](const Eigen::Vector3f& p) {
    const auto x = static_cast<std::uint64_t>(floor_to_int(static_cast<double>(p.x()) * inverse) - lo[0]);
    const auto y = static_cast<std::uint64_t>(floor_to_int(static_cast<double>(p.y()) * inverse) - lo[1]);
    const auto z = static_cast<std::uint64_t>(floor_to_int(static_cast<double>(p.z()) * inverse) - lo[2]);
    return (((z << bits[1]) | y) << bits[0]) | x;
  };

  const int index_bits = bit_width(cloud.size() - 1);
  if (key_bits <= 64 - index_bits) {
    // Pass 2: one word per point, key above the cloud index; pass 3: radix sort on the key bits.
    std::vector<std::uint64_t> words;
    words.reserve(count);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (usable(i)) words.push_back((key_of(cloud.points[i]) << index_bits) | i);
    }
    radix_sort_bits(words, index_bits, key_bits);
    const std::uint64_t index_mask = (std::uint64_t{1} << index_bits) - 1;
    average_runs(
        cloud, words.size(), [&](std::size_t j) { return words[j] >> index_bits; },
        [&](std::size_t j) { return static_cast<std::size_t>(words[j] & index_mask); }, out);
  } else {
    std::vector<std::pair<std::uint64_t, std::size_t>> pairs;
    pairs.reserve(count);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (usable(i)) pairs.emplace_back(key_of(cloud.points[i]), i);
    }
    std::sort(pairs.begin(), pairs.end());
    average_runs(
        cloud, pairs.size(), [&](std::size_t j) { return pairs[j].first; },
        [&](std::size_t j) { return pairs[j].second; }, out);
  }
  out.width = out.points.size();
  out.height = 1;
  return out;
}

}  // namespace recal
