#include "recal/search/kd_tree.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>

namespace recal {

namespace {

// nanoflann's dataset interface over the compact copy of the points.
struct PointArray {
  std::vector<Eigen::Vector3f> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][static_cast<Eigen::Index>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointArray>, PointArray, 3,
                                                  std::uint32_t>;

// Collects radius hits straight into recal::Neighbor, without nanoflann's pair vector.
class RadiusCollector {
 public:
  using DistanceType = float;
  using IndexType = std::uint32_t;
  RadiusCollector(float radius_sq, std::vector<Neighbor>& out) : radius_sq_(radius_sq), out_(out) {}
  void init() { out_.clear(); }
  void clear() { out_.clear(); }
  std::size_t size() const { return out_.size(); }
  bool full() const { return true; }
  bool addPoint(float distance_sq, std::uint32_t index) {
    if (distance_sq < radius_sq_) out_.push_back({index, distance_sq});
    return true;
  }
  float worstDist() const { return radius_sq_; }

 private:
  float radius_sq_;
  std::vector<Neighbor>& out_;
};

// Collects the k nearest straight into recal::Neighbor, closest first (insertion into a sorted array, as k is
// small), so no index/distance side arrays and no heap buffers for any k.
class KnnCollector {
 public:
  using DistanceType = float;
  using IndexType = std::uint32_t;
  KnnCollector(std::size_t k, Neighbor* out) : k_(k), out_(out) {}
  std::size_t size() const { return count_; }
  bool full() const { return count_ == k_; }
  bool addPoint(float distance_sq, std::uint32_t index) {
    std::size_t i = count_;
    // Ties keep the point found first; the traversal order is fixed, so results are reproducible.
    for (; i > 0 && out_[i - 1].distance_sq > distance_sq; --i) {
      if (i < k_) out_[i] = out_[i - 1];
    }
    if (i < k_) out_[i] = {index, distance_sq};
    if (count_ < k_) ++count_;
    return true;
  }
  float worstDist() const {
    return count_ < k_ ? std::numeric_limits<float>::max() : out_[k_ - 1].distance_sq;
  }

 private:
  std::size_t k_;
  Neighbor* out_;
  std::size_t count_ = 0;
};

// The single nearest point within a bound: the bound prunes the traversal from the start, which is what makes
// gated association queries (max_distance_sq of a few centimetres) cheap.
class NearestCollector {
 public:
  using DistanceType = float;
  using IndexType = std::uint32_t;
  // The leaf test is "distance < worst", so start just above the bound to include points exactly on it.
  explicit NearestCollector(float max_distance_sq)
      : best_(std::nextafter(max_distance_sq, std::numeric_limits<float>::infinity())) {}
  std::size_t size() const { return found_ ? 1 : 0; }
  bool full() const { return true; }
  bool addPoint(float distance_sq, std::uint32_t index) {
    if (distance_sq < best_) {
      best_ = distance_sq;
      index_ = index;
      found_ = true;
    }
    return true;
  }
  float worstDist() const { return best_; }
  Neighbor result() const { return {index_, best_}; }

 private:
  float best_;
  std::uint32_t index_ = 0;
  bool found_ = false;
};

// The closest two within a bound: as NearestCollector for the closest (the same traversal keeps the same point on
// ties), plus the runner-up's distance.
class TwoNearestCollector {
 public:
  using DistanceType = float;
  using IndexType = std::uint32_t;
  explicit TwoNearestCollector(float max_distance_sq)
      : best_(std::nextafter(max_distance_sq, std::numeric_limits<float>::infinity())), second_(best_) {}
  std::size_t size() const { return found_ ? 1 : 0; }
  bool full() const { return true; }
  bool addPoint(float distance_sq, std::uint32_t index) {
    if (distance_sq < best_) {
      second_ = best_;
      best_ = distance_sq;
      index_ = index;
      found_ = true;
    } else if (distance_sq < second_) {
      second_ = distance_sq;
    }
    return true;
  }
  float worstDist() const { return second_; }
  Neighbor result() const { return {index_, best_}; }
  float second() const { return second_; }

 private:
  float best_;
  float second_;
  std::uint32_t index_ = 0;
  bool found_ = false;
};

}  // namespace

struct KdTree::Impl {
  PointArray data;
  std::vector<std::uint32_t> original_index;  // data.points[i] came from cloud index original_index[i]
  std::unique_ptr<Index> index;

  void build(int leaf_size) {
    if (data.points.empty()) return;
    index = std::make_unique<Index>(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(
                                                 static_cast<std::size_t>(std::max(1, leaf_size))));
    index->buildIndex();
  }
};

KdTree::KdTree() : impl_(std::make_unique<Impl>()) {}

KdTree::KdTree(const PointCloud& cloud, int leaf_size) : impl_(std::make_unique<Impl>()) {
  impl_->data.points.reserve(cloud.size());
  impl_->original_index.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.is_valid(i) && cloud.points[i].allFinite()) {
      impl_->data.points.push_back(cloud.points[i]);
      impl_->original_index.push_back(static_cast<std::uint32_t>(i));
    }
  }
  impl_->build(leaf_size);
}

KdTree::KdTree(const std::vector<Eigen::Vector3f>& points, int leaf_size) : impl_(std::make_unique<Impl>()) {
  impl_->data.points.reserve(points.size());
  impl_->original_index.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].allFinite()) {
      impl_->data.points.push_back(points[i]);
      impl_->original_index.push_back(static_cast<std::uint32_t>(i));
    }
  }
  impl_->build(leaf_size);
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

std::size_t KdTree::size() const { return impl_->data.points.size(); }

bool KdTree::nearest(const Eigen::Vector3f& query, Neighbor& out, float max_distance_sq) const {
  if (!impl_->index) return false;
  if (!(max_distance_sq >= 0)) return false;
  NearestCollector collector(max_distance_sq);
  impl_->index->findNeighbors(collector, query.data(), nanoflann::SearchParams());
  if (collector.size() == 0) return false;
  out = collector.result();
  out.index = impl_->original_index[out.index];
  return true;
}

bool KdTree::nearest_two(const Eigen::Vector3f& query, Neighbor& out, float& second_distance_sq,
                         float max_distance_sq) const {
  if (!impl_->index) return false;
  if (!(max_distance_sq >= 0)) return false;
  TwoNearestCollector collector(max_distance_sq);
  impl_->index->findNeighbors(collector, query.data(), nanoflann::SearchParams());
  if (collector.size() == 0) return false;
  out = collector.result();
  out.index = impl_->original_index[out.index];
  second_distance_sq = std::min(collector.second(), max_distance_sq);
  return true;
}

std::size_t KdTree::knn(const Eigen::Vector3f& query, std::size_t k, std::vector<Neighbor>& out) const {
  out.clear();
  if (!impl_->index || k == 0) return 0;
  out.resize(std::min(k, impl_->data.points.size()));
  KnnCollector collector(out.size(), out.data());
  impl_->index->findNeighbors(collector, query.data(), nanoflann::SearchParams());
  out.resize(collector.size());
  for (Neighbor& n : out) n.index = impl_->original_index[n.index];
  return out.size();
}

std::size_t KdTree::radius(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out,
                           bool sorted) const {
  out.clear();
  if (!impl_->index || !(radius > 0)) return 0;
  RadiusCollector collector(radius * radius, out);
  impl_->index->findNeighbors(collector, query.data(), nanoflann::SearchParams(32, 0.0f, false));
  for (Neighbor& n : out) n.index = impl_->original_index[n.index];
  if (sorted) {
    std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
      return a.distance_sq < b.distance_sq || (a.distance_sq == b.distance_sq && a.index < b.index);
    });
  }
  return out.size();
}

}  // namespace recal
