#include "recal/registration/fpfh_matching.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "recal/core/error.hpp"

namespace recal {

namespace {

// nanoflann's dataset interface over a compact column-major copy of the indexed descriptors.
struct DescriptorArray {
  Eigen::MatrixXf columns;  // dims x indexed
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(columns.cols()); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return columns(static_cast<Eigen::Index>(dim), static_cast<Eigen::Index>(i));
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

// The k best hits, closest first (equal distances by index), written straight into recal::Neighbor.
class KnnCollector {
 public:
  using DistanceType = float;
  using IndexType = std::uint32_t;
  KnnCollector(std::size_t k, std::vector<Neighbor>& out) : k_(k), out_(out) { out_.clear(); }
  std::size_t size() const { return out_.size(); }
  bool full() const { return out_.size() == k_; }
  bool addPoint(float distance_sq, std::uint32_t index) {
    if (full() && !(distance_sq < out_.back().distance_sq ||
                    (distance_sq == out_.back().distance_sq && index < out_.back().index))) {
      return true;
    }
    if (full()) out_.pop_back();
    auto at = std::upper_bound(out_.begin(), out_.end(), Neighbor{index, distance_sq},
                               [](const Neighbor& a, const Neighbor& b) {
                                 return a.distance_sq < b.distance_sq ||
                                        (a.distance_sq == b.distance_sq && a.index < b.index);
                               });
    out_.insert(at, Neighbor{index, distance_sq});
    return true;
  }
  float worstDist() const { return full() ? out_.back().distance_sq : std::numeric_limits<float>::max(); }

 private:
  std::size_t k_;
  std::vector<Neighbor>& out_;
};

// L2_Adaptor (not L2_Simple_Adaptor): it stops summing a candidate's distance once it exceeds the current worst,
// which pays off in 33 dimensions.
using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Adaptor<float, DescriptorArray>, DescriptorArray,
                                                  -1, std::uint32_t>;

constexpr std::uint32_t kNone = 0xffffffffu;

struct Nearest {
  std::uint32_t index = kNone;  // best hit, kNone when the query has no descriptor or the index is empty
  float distance_sq = 0;
  float second_distance_sq = std::numeric_limits<float>::infinity();  // when k = 2 found a second hit
};

}  // namespace

struct FeatureIndex::Impl {
  int dims = 0;
  DescriptorArray data;
  std::vector<std::uint32_t> original_index;  // data column i came from column original_index[i]
  std::unique_ptr<Index> index;
};

FeatureIndex::FeatureIndex(const Eigen::MatrixXf& descriptors, const std::vector<std::uint8_t>& valid,
                           int leaf_size)
    : impl_(std::make_unique<Impl>()) {
  const auto n = static_cast<std::size_t>(descriptors.cols());
  if (!valid.empty() && valid.size() != n) {
    throw Error("FeatureIndex: " + std::to_string(valid.size()) + " validity flags for " + std::to_string(n) +
                    " descriptors",
                ErrorKind::kUsage);
  }
  impl_->dims = static_cast<int>(descriptors.rows());
  for (std::size_t i = 0; i < n; ++i) {
    if ((valid.empty() || valid[i]) && descriptors.col(static_cast<Eigen::Index>(i)).allFinite()) {
      impl_->original_index.push_back(static_cast<std::uint32_t>(i));
    }
  }
  impl_->data.columns.resize(descriptors.rows(), static_cast<Eigen::Index>(impl_->original_index.size()));
  for (std::size_t j = 0; j < impl_->original_index.size(); ++j) {
    impl_->data.columns.col(static_cast<Eigen::Index>(j)) = descriptors.col(impl_->original_index[j]);
  }
  if (impl_->original_index.empty() || impl_->dims == 0) return;
  // The constructor builds the tree.
  impl_->index = std::make_unique<Index>(impl_->dims, impl_->data,
                                         nanoflann::KDTreeSingleIndexAdaptorParams(
                                             static_cast<std::size_t>(std::max(1, leaf_size))));
}

FeatureIndex::~FeatureIndex() = default;
FeatureIndex::FeatureIndex(FeatureIndex&&) noexcept = default;
FeatureIndex& FeatureIndex::operator=(FeatureIndex&&) noexcept = default;

int FeatureIndex::dims() const { return impl_->dims; }
std::size_t FeatureIndex::size() const { return impl_->original_index.size(); }

std::size_t FeatureIndex::knn(const float* query, std::size_t k, std::vector<Neighbor>& out) const {
  out.clear();
  if (!impl_->index || k == 0) return 0;
  KnnCollector collector(k, out);
  impl_->index->findNeighbors(collector, query, nanoflann::SearchParams());
  for (Neighbor& nb : out) nb.index = impl_->original_index[nb.index];
  return out.size();
}

namespace {

// The k (1 or 2) nearest indexed descriptors of every valid query column.
std::vector<Nearest> nearest_of_each(const FpfhFeatures& queries, const FeatureIndex& index, std::size_t k,
                                     int num_threads) {
  const int count = static_cast<int>(queries.descriptors.cols());
  std::vector<Nearest> out(static_cast<std::size_t>(count));
#pragma omp parallel num_threads(num_threads) if (num_threads > 1 && count >= 512)
  {
    std::vector<Neighbor> hits;
#pragma omp for schedule(dynamic, 64)
    for (int i = 0; i < count; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if (!queries.valid[si] || !queries.descriptors.col(i).allFinite()) continue;
      if (index.knn(queries.descriptors.col(i).data(), k, hits) == 0) continue;
      out[si].index = hits[0].index;
      out[si].distance_sq = hits[0].distance_sq;
      if (hits.size() > 1) out[si].second_distance_sq = hits[1].distance_sq;
    }
  }
  return out;
}

}  // namespace

std::vector<FeatureMatch> match_features(const FpfhFeatures& source, const FpfhFeatures& target,
                                         const FeatureMatchOptions& options) {
  if (source.descriptors.rows() != target.descriptors.rows()) {
    throw Error("match_features: source descriptors have " + std::to_string(source.descriptors.rows()) +
                    " dimensions, target " + std::to_string(target.descriptors.rows()),
                ErrorKind::kUsage);
  }
  for (const FpfhFeatures* f : {&source, &target}) {
    if (f->valid.size() != static_cast<std::size_t>(f->descriptors.cols())) {
      throw Error("match_features: " + std::to_string(f->valid.size()) + " validity flags for " +
                      std::to_string(f->descriptors.cols()) + " descriptors",
                  ErrorKind::kUsage);
    }
  }
  if (options.num_threads < 1) throw Error("match_features: num_threads must be >= 1", ErrorKind::kUsage);
  if (!(options.max_ratio > 0 && options.max_ratio <= 1)) {
    throw Error("match_features: max_ratio must lie in (0, 1]", ErrorKind::kUsage);
  }
  const bool ratio_test = options.max_ratio < 1;
  const std::vector<Nearest> forward =
      nearest_of_each(source, FeatureIndex(target.descriptors, target.valid), ratio_test ? 2 : 1,
                      options.num_threads);
  std::vector<Nearest> backward;
  if (options.mutual) {
    backward = nearest_of_each(target, FeatureIndex(source.descriptors, source.valid), 1, options.num_threads);
  }

  std::vector<FeatureMatch> matches;
  const float ratio_sq = options.max_ratio * options.max_ratio;
  for (std::size_t i = 0; i < forward.size(); ++i) {
    const Nearest& f = forward[i];
    if (f.index == kNone) continue;
    // Ratio on distances: d1 < r d2  <=>  d1^2 < r^2 d2^2.
    if (ratio_test && !(f.distance_sq < ratio_sq * f.second_distance_sq)) continue;
    if (options.mutual && backward[f.index].index != i) continue;
    matches.push_back({static_cast<std::uint32_t>(i), f.index, f.distance_sq});
  }
  return matches;
}

}  // namespace recal
